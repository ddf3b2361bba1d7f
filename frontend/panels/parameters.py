"""Parameter editor: pick any coefficient or particular, see its symbol, unit and published value, change it
by percent (slider) or to an absolute value, reset one or all."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import viser

from frontend.panels import Context
from frontend.quiet import is_quiet, quietly
from frontend.state import ParameterEdit, Settings
from shared_models import ParameterInfo, VesselDetail


def label(p: ParameterInfo) -> str:
    return f"{p.name}  ({p.group})"


def describe(p: ParameterInfo, edit: ParameterEdit | None) -> str:
    now = p.value
    if edit is not None:
        now = edit.absolute if edit.absolute is not None else p.value * (1 + edit.percent / 100)
    derived = " Derived: recomputed from its inputs unless changed here." if p.derived else ""
    return (
        f"**{p.symbol}** = {p.value:.6g} {p.unit} (published, {p.source})  \n"
        f"now: **{now:.6g} {p.unit}** (admissible: {p.admissible})  \n{p.description}{derived}"
    )


def summary(edits: tuple[tuple[str, ParameterEdit], ...], params: dict[str, ParameterInfo]) -> str:
    if not edits:
        return "_All parameters at their published values._"
    rows = []
    for name, e in edits:
        unit = params[name].unit if name in params else ""
        rows.append(
            f"- `{name}`: "
            + (f"= {e.absolute:.6g} {unit}" if e.absolute is not None else f"{e.percent:+.0f} %")
        )
    return "**Changed:**\n" + "\n".join(rows)


@dataclass
class ParameterPanel:
    choice: viser.GuiDropdownHandle[str]
    info: viser.GuiMarkdownHandle
    percent: viser.GuiSliderHandle[float]
    absolute: viser.GuiNumberHandle[float]
    apply_absolute: viser.GuiButtonHandle
    reset_one: viser.GuiButtonHandle
    reset_all: viser.GuiButtonHandle
    changed: viser.GuiMarkdownHandle
    params: dict[str, ParameterInfo]
    by_label: dict[str, str]

    def load(self, parameters: list[ParameterInfo]) -> None:
        """The parameters the vessel's model uses (changing an unused one would change nothing, and the
        service refuses it)."""
        used = [p for p in parameters if p.unused is None]
        self.params = {p.name: p for p in used}
        self.by_label = {label(p): p.name for p in used}
        self.choice.options = list(self.by_label)
        self.choice.value = next(iter(self.by_label))

    def selected(self) -> ParameterInfo:
        return self.params[self.by_label[self.choice.value]]

    def show_vessel(self, detail: VesselDetail, _: Settings) -> None:
        with quietly():
            self.load(detail.parameters)
            self.absolute.value = self.selected().value
            self.percent.value = 0.0

    def show_settings(self, settings: Settings) -> None:
        """The selected parameter's edit and the list of changes from ``settings``."""
        if not self.params:
            return
        with quietly():
            edit = dict(settings.edits).get(self.selected().name)
            self.percent.value = edit.percent if edit is not None and edit.absolute is None else 0.0
        self.show(settings)

    def select(self, name: str) -> None:
        label_of = {v: k for k, v in self.by_label.items()}
        if name in label_of:
            with quietly():
                self.choice.value = label_of[name]

    def show(self, settings: Settings) -> None:
        if not self.params:
            return
        p = self.selected()
        edit = dict(settings.edits).get(p.name)
        self.info.content = describe(p, edit)
        self.changed.content = summary(settings.edits, self.params)


def build(ctx: Context, read: Callable[[], Settings]) -> ParameterPanel:
    """``read()``: the Run tab's settings as the controls show them."""
    gui = ctx.gui
    with gui.add_folder("Parameters", expand_by_default=False):
        choice = gui.add_dropdown("Parameter", options=["(loading)"])
        info = gui.add_markdown("")
        percent = gui.add_slider("Change (%)", min=-50.0, max=50.0, step=1.0, initial_value=0.0)
        absolute = gui.add_number("Absolute value", initial_value=0.0, step=1e-6)
        apply_absolute = gui.add_button("Set absolute value")
        reset_one = gui.add_button("Reset this parameter")
        reset_all = gui.add_button("Reset all parameters")
        changed = gui.add_markdown("")
    panel = ParameterPanel(
        choice, info, percent, absolute, apply_absolute, reset_one, reset_all, changed, {}, {}
    )
    ctx.notices.name_fields(lambda: {f"parameters.{n}": f"parameter {n}" for n in panel.params})
    _wire(ctx, panel, read)
    return panel


def _wire(ctx: Context, p: ParameterPanel, read: Callable[[], Settings]) -> None:
    st = ctx.state

    def edit(name: str, change: ParameterEdit | None) -> None:
        """``change`` of parameter ``name`` (None: back to published) into the settings, then a run."""
        with st.lock:
            st.settings = st.settings.with_edit(name, change)
        p.show(st.settings)
        ctx.worker.request_run(read())

    @p.choice.on_update
    def _(_: viser.GuiEvent) -> None:
        if is_quiet() or not p.params:
            return
        e = dict(st.settings.edits).get(p.selected().name, ParameterEdit())
        with quietly():
            p.percent.value = e.percent if e.absolute is None else 0.0
            p.absolute.value = e.absolute if e.absolute is not None else p.selected().value
        p.show(st.settings)

    @p.percent.on_update
    def _(_: viser.GuiEvent) -> None:
        if is_quiet() or not p.params:
            return
        edit(p.selected().name, ParameterEdit(percent=float(p.percent.value)))

    @p.apply_absolute.on_click
    def _(_: viser.GuiEvent) -> None:
        if not p.params:
            return
        with quietly():
            p.percent.value = 0.0
        edit(p.selected().name, ParameterEdit(absolute=float(p.absolute.value)))

    @p.reset_one.on_click
    def _(_: viser.GuiEvent) -> None:
        if not p.params:
            return
        with quietly():
            p.percent.value = 0.0
            p.absolute.value = p.selected().value
        edit(p.selected().name, None)

    @p.reset_all.on_click
    def _(_: viser.GuiEvent) -> None:
        with st.lock:
            st.settings = replace(st.settings, edits=())
        with quietly():
            p.percent.value = 0.0
            if p.params:
                p.absolute.value = p.selected().value
        p.show(st.settings)
        ctx.worker.request_run(read())

    ctx.events.on("vessel", p.show_vessel)
    ctx.events.on("run", lambda: p.show(st.settings))
