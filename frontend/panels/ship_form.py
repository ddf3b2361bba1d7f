"""The Ship tab's main-particulars form (:class:`ParticularsForm`): a model (``mmg``: the MMG standard
method; ``linear``: Clarke et al. 1983) and one :class:`~frontend.panels.fields.NumberField` per
particular, labelled with its unit, with its symbol, allowed range and meaning under it and as a tooltip.

The form builds itself from :data:`shared_models.particulars.PARTICULARS` (the backend checks the same
ranges; a test compares them), so a particular added there appears here by itself: the required ones in
view, the optional ones in a folder, each with a tick box (sent only when ticked; otherwise the backend's
default, shown). A value outside its range is refused beside its box and never sent; a range that depends
on another particular (the beam below the length) is checked again whenever that one changes.

The rest of the tab (the name, the coefficient table, saving, the answer with its derived table, stored
ships) is :mod:`frontend.panels.ship`; the table's parsing and the request's body,
:mod:`frontend.state.ship_table`."""

from __future__ import annotations

from dataclasses import dataclass
from html import escape

import viser

from frontend.panels.fields import MESSAGE_STYLE, NumberField, fmt, refused
from frontend.state import SettingsError
from shared_models.particulars import EXAMPLE, MODELS, PARTICULARS, Particular, refusal

ABOUT_STYLE = "font-size:11px;color:#666;line-height:1.3;margin:-6px 0 4px 0;padding-left:4px"


def html_message(why: str) -> str:
    """A refusal as shown beside a control ("" when there is none)."""
    return f'<div style="{MESSAGE_STYLE}">⚠ {escape(why, quote=False)}</div>' if why else ""


def about_html(p: Particular) -> str:
    """The line under a particular's box: its symbol, allowed range with the unit, and meaning."""
    unit = f" {p.unit}" if p.unit else ""
    return (
        f'<div style="{ABOUT_STYLE}"><b>{escape(p.symbol)}</b> {escape(p.allowed())}{escape(unit)}: '
        f"{escape(p.meaning)}</div>"
    )


def meaning_table() -> str:
    """Every particular: unit, allowed range, default and meaning (the fields' tooltips, all at once)."""
    rows = [
        "| particular | unit | allowed | default | meaning |",
        "| --- | --- | --- | --- | --- |",
    ]
    for p in PARTICULARS:
        default = p.default_text or (fmt(p.default) if p.default is not None else "")
        symbol = "" if p.symbol == p.label else f" {p.symbol}"  # "GM", not "GM GM"
        rows.append(
            f"| {p.label}{symbol} (`{p.name}`) | {p.unit or '–'} | {p.allowed()} "
            f"| {'required' if p.required else default} | {p.meaning} |"
        )
    return "\n".join(rows)


@dataclass
class ParticularField:
    spec: Particular
    box: NumberField
    given: viser.GuiCheckboxHandle | None  # an optional particular: sent only when ticked
    why: str = ""  # the range check's refusal (beside the box), "" if accepted

    @property
    def sent(self) -> bool:
        return self.given is None or bool(self.given.value)


class ParticularsForm:
    """The "Main particulars" folder: the model, every particular's box, and what each one means."""

    def __init__(self, gui: viser.GuiApi) -> None:
        with gui.add_folder("Main particulars") as self.folder:
            self.model = gui.add_dropdown(
                "Model", options=list(MODELS), initial_value="mmg", hint="mmg or linear: see below"
            )
            self.model_note = gui.add_markdown("")
            self.fields = {p.name: self._particular(gui, p) for p in PARTICULARS if p.required}
            with gui.add_folder("Optional particulars", expand_by_default=False):
                gui.add_markdown("_Ticked: sent; unticked: the backend's default (shown) is used._")
                self.fields.update({p.name: self._particular(gui, p) for p in PARTICULARS if not p.required})
            with gui.add_folder("What each particular means", expand_by_default=False):
                gui.add_markdown(meaning_table())
        self.model.on_update(lambda _: self._show_model())
        for f in self.fields.values():
            f.box.on_update(lambda _: self.check_all())
            if f.given is not None:
                f.given.on_update(lambda _, f=f: self._toggle(f))  # type: ignore[misc]
        self._show_model()
        self.check_all()

    def _particular(self, gui: viser.GuiApi, p: Particular) -> ParticularField:
        unit = f" ({p.unit})" if p.unit else ""
        # the label is the word and the unit (viser's label column is narrow, and breaks a label after
        # "_": "Rudder area A_R (m²)" was shown as "A_" / "R (m²)"); the symbol, the allowed range and the
        # meaning are on a line under the box, always in view (the tooltip says them too)
        # the constant, inclusive ends go to the box itself; the others (an open end, another particular
        # times a factor) are checked here, beside the same box
        lo = p.lower.factor if p.lower is not None and not p.lower.of and not p.lower.exclusive else None
        hi = p.upper.factor if p.upper is not None and not p.upper.of and not p.upper.exclusive else None
        hint = f"{p.symbol}, allowed {p.allowed()}{unit}. {p.meaning}"
        given = None
        if not p.required:
            default = p.default_text or fmt(p.default or 0.0)
            given = gui.add_checkbox(f"Give the {p.label.lower()}", False, hint=f"default: {default}")
        initial = EXAMPLE.get(p.name, p.default if p.default is not None else 1.0)
        box = NumberField(gui, f"{p.label}{unit}", initial, lo, hi, unit=p.unit, hint=hint, integer=p.integer)
        gui.add_html(about_html(p), order=box.order + 0.5)  # right under the box, above its refusal
        if given is not None:
            box.disabled = True
        return ParticularField(p, box, given)

    def labels(self) -> dict[str, str]:
        """The backend's field names of the particulars -> their boxes' labels (for the notices)."""
        return {f"particulars.{n}": f.box.label for n, f in self.fields.items()}

    # --- what the fields show ------------------------------------------------------------------------

    def _show_model(self) -> None:
        self.model_note.content = f"_{MODELS[self.model.value]}._"

    def _toggle(self, f: ParticularField) -> None:
        f.box.disabled = not f.sent
        self.check_all()

    def values_now(self) -> dict[str, float]:
        """The particulars the boxes hold now (the last accepted value of each sent one)."""
        return {n: f.box.value for n, f in self.fields.items() if f.sent}

    def check_all(self) -> None:
        """Every sent box's range against the others (a change of the length moves the beam's range); an
        unticked optional one shows the default the backend takes."""
        values = self.values_now()
        for n, f in self.fields.items():
            if not f.sent:
                f.why = ""
                if n == "rudder_aspect_ratio" and values.get("rudder_area_m2", 0.0) > 0.0:
                    f.box.show(values["rudder_height_m"] ** 2 / values["rudder_area_m2"])
                elif f.spec.default is not None:
                    f.box.show(f.spec.default)
                continue
            if f.box.error:  # the box's own refusal (not a number, below its floor) stands
                f.why = ""
                continue
            why = refusal(n, f.box.value, values) or ""
            f.why = why
            f.box.message.content = html_message(why)
            f.box.message.visible = bool(why) and f.box.visible

    def refused_particular(self) -> str | None:
        """ "label: why" of the first box refused (by itself or its range), None if all are accepted."""
        boxes = [f.box for f in self.fields.values() if f.sent]
        first = refused(boxes)
        if first is not None:
            return first
        for f in self.fields.values():
            if f.sent and f.why:
                return f"{f.box.label}: {f.why}"
        return None

    def show_refusal(self, name: str, why: str) -> bool:
        """The backend's refusal of the particular ``name`` beside its box; False if no box is ``name``."""
        f = self.fields.get(name)
        if f is None:
            return False
        f.why = why
        f.box.message.content = html_message(why)
        f.box.message.visible = bool(why)
        return True

    # --- the request ---------------------------------------------------------------------------------

    def body(self, name: str) -> dict[str, object]:
        """The POST /vessels body of the ship ``name`` from these particulars; SettingsError on
        ``particulars`` with "label: why" of the first box refused (nothing is sent then)."""
        self.check_all()
        why = self.refused_particular()
        if why is not None:
            raise SettingsError(why, "particulars")
        values: dict[str, float | int] = {}
        for n, f in self.fields.items():
            if f.sent:
                values[n] = int(f.box.value) if f.spec.integer else f.box.value
        return {"from": "particulars", "name": name, "model": self.model.value, "particulars": values}
