"""The Ship tab (issue 26 item 3): a user's own ship, stored on the backend (``POST /vessels``) and then
usable in every tab like a built-in one.

Two ways to define it:

- **Main particulars** and a model: the form is :class:`frontend.panels.ship_form.ParticularsForm`, one
  checked box per particular of :mod:`shared_models.particulars`.
- **A coefficient table** (here): a built-in or stored ship (``base``) whose values the lines given
  replace, or a family and its complete table; the lines ("name, value") are typed or loaded from a file.
  Reading the lines and files, and the request's body, is :mod:`frontend.state.ship_table` (no viser).

Saving (here) shows the backend's answer: the id, the delete token (shown once: keep it), the ``?vessel=``
link, the warnings (a particular outside a regression's data) and the derived parameter table with every
source. A stored ship can be opened in the Run tab, and deleted with its token. The Run tab's vessel picker
lists stored ships marked "★ … (stored)" (:func:`frontend.panels.controls.vessel_options`): the session
refreshes it after each save or deletion here (other tabs list them when they are next opened)."""

from __future__ import annotations

from collections.abc import Callable
from html import escape
from typing import Any

import viser

from frontend.client import ApiError
from frontend.figures import model_doc
from frontend.panels import Context
from frontend.panels.controls import vessel_options
from frontend.panels.fields import fmt
from frontend.panels.ship_form import ParticularsForm, html_message
from frontend.quiet import is_quiet, quietly
from frontend.state import ParameterEdit, SettingsError
from frontend.state.ship_table import parse_lines, parse_table, ship_name, table_body
from shared_models import VesselDetail, VesselSummary
from shared_models.stored_vessels import MAX_VESSEL_NAME, StoredVessel

FROM_PARTICULARS = "Main particulars"
FROM_TABLE = "A coefficient table"  # a built-in ship changed, or a family's whole table
NO_BASE = "— none: a family's whole table —"
NO_STORED = "(no stored ship yet)"
REFUSED = "The ship was refused"


def format_lines(values: dict[str, float]) -> str:
    """``values`` as the lines :func:`~frontend.state.ship_table.parse_lines` reads back, every digit kept."""
    return "\n".join(f"{name}, {fmt(x)}" for name, x in values.items())


class ShipPanel:
    def __init__(
        self,
        ctx: Context,
        vessels: list[VesselSummary],
        dashboard_url: str | None,
        on_stored: Callable[[], list[VesselSummary]],
        open_vessel: Callable[[str], None],
    ) -> None:
        """``on_stored``: the session's refresh after a save or a deletion (GET /vessels into every picker;
        returns the list); ``open_vessel``: show a vessel in the Run tab (and run it)."""
        self.ctx = ctx
        self.api = ctx.worker.api
        self.dashboard_url = dashboard_url
        self.on_stored = on_stored
        self.open_vessel = open_vessel
        self.tokens: dict[str, str] = {}  # this tab's ships: id -> delete token (shown once by the backend)
        self.saved: StoredVessel | None = None  # the last answer of a save in this tab
        self.shown: VesselDetail | None = None  # the ship whose table the result shows
        self.deleted: list[str] = []
        self.table_extra: dict[str, Any] = {}
        self._bases: dict[str, str] = {}
        self._stored: dict[str, str] = {}
        self._families: list[str] = []
        gui = ctx.gui
        gui.add_markdown(
            "Define **your own ship**: from its main particulars (every coefficient from published "
            "regressions) or from a coefficient table. Saved on the backend, it is a vessel like the "
            "built-in ones: in the Run tab's picker (★), the Model tab, manoeuvres, studies and links. "
            "How and with which regressions: `docs/own-ship.md`."
        )
        self.name = gui.add_text("Name", initial_value="My feeder", hint=f"1 to {MAX_VESSEL_NAME} characters")
        self.name_message = gui.add_html("", visible=False)
        self.mode = gui.add_dropdown("Define from", options=[FROM_PARTICULARS, FROM_TABLE])
        self.form = ParticularsForm(gui)
        with gui.add_folder("Coefficient table", visible=False) as self.table_folder:
            self.base = gui.add_dropdown(
                "Start from", options=[NO_BASE], hint="a ship whose values the lines below replace"
            )
            self.family = gui.add_dropdown(
                "Family", options=["mmg"], visible=False, hint="the equations; the lines give every parameter"
            )
            self.upload = gui.add_upload_button(
                "Load a table (JSON or CSV)",
                icon=viser.Icon.UPLOAD,
                mime_type=".json,.csv,application/json,text/csv,text/plain",
                hint='CSV: name,value rows. JSON: {"parameters": {...}}, a GET /vessels/{id} answer, '
                "or {name: value}",
            )
            self.values = gui.add_text(
                "Values (name, value)",
                initial_value="",
                multiline=True,
                hint="one parameter a line, e.g. “N_|u|r, -1e7”: absolute values in the table's units",
            )
            self.values_message = gui.add_html("", visible=False)
            with gui.add_folder("The starting ship's table", expand_by_default=False):
                self.base_table = gui.add_html("")
        self.save = gui.add_button("Save the ship", icon=viser.Icon.DEVICE_FLOPPY, color="green")
        with gui.add_folder("Saved ship"):
            self.result = gui.add_markdown("_Not saved yet._")
            self.open_run = gui.add_button(
                "Open it in the Run tab", icon=viser.Icon.PLAYER_PLAY, disabled=True
            )
            self.warnings = gui.add_markdown("")
            self.table = gui.add_html("")
        with gui.add_folder("Stored ships", expand_by_default=False):
            self.stored = gui.add_dropdown("Stored ship", options=[NO_STORED])
            self.token = gui.add_text(
                "Delete token", initial_value="", hint="the token its save showed (only its creator has it)"
            )
            self.delete = gui.add_button("Delete the stored ship", icon=viser.Icon.TRASH, color="red")
            self.delete_message = gui.add_markdown("")
        self.set_vessels(vessels)
        self._wire()
        ctx.notices.name_fields(self.labels)

    # --- building ------------------------------------------------------------------------------------

    def labels(self) -> dict[str, str]:
        """The backend's field names -> this tab's labels (for the notices)."""
        out = self.form.labels()
        out.update({"name": self.name.label, "parameters": self.values.label, "base": self.base.label})
        out["family"] = self.family.label
        return out

    def set_vessels(self, vessels: list[VesselSummary]) -> None:
        """The ships one can start from, the families, and the stored ships (after a save or deletion)."""
        options = vessel_options(vessels)
        self._bases = {NO_BASE: "", **options}
        self._stored = {label: vid for label, vid in options.items() if vid.startswith("s-")}
        families = sorted({v.family for v in vessels if v.family and v.origin == "builtin"})
        self._families = families or ["mmg"]
        with quietly():
            shown_base = self._bases.get(self.base.value, "")
            self.base.options = list(self._bases)
            self.base.value = self._label(self._bases, shown_base) or NO_BASE
            family = self.family.value
            self.family.options = self._families
            self.family.value = family if family in self._families else self._families[0]
            shown = self._stored.get(self.stored.value)
            self.stored.options = list(self._stored) or [NO_STORED]
            self.stored.value = self._label(self._stored, shown or "") or self.stored.options[0]
        self._show_token()

    @staticmethod
    def _label(options: dict[str, str], vessel_id: str) -> str | None:
        return next((label for label, vid in options.items() if vid == vessel_id and vid), None)

    def _wire(self) -> None:
        self.mode.on_update(lambda _: self._show_mode())
        self.base.on_update(lambda _: None if is_quiet() else self._show_base())
        self.family.on_update(lambda _: None if is_quiet() else self._show_base())
        self.upload.on_upload(lambda e: self._uploaded(e.target.value))
        self.values.on_update(lambda _: None if is_quiet() else self._show_base(fetch=False))
        self.save.on_click(lambda _: self.submit())
        self.open_run.on_click(lambda _: self._open())
        self.stored.on_update(lambda _: None if is_quiet() else self._show_stored())
        self.delete.on_click(lambda _: self.remove())

    # --- what the fields show ------------------------------------------------------------------------

    def _show_mode(self) -> None:
        table = self.mode.value == FROM_TABLE
        self.form.folder.visible = not table
        self.table_folder.visible = table
        if table and not self.base_table.content:
            self._show_base()

    def _show_base(self, fetch: bool = True) -> None:
        """The starting ship's table, the lines' values highlighted (or the family chosen)."""
        base = self._bases.get(self.base.value, "")
        self.family.visible = not base
        try:
            edits = {n: ParameterEdit(absolute=x) for n, x in parse_lines(str(self.values.value)).items()}
            self._message(self.values_message, "")
        except ValueError as err:
            edits = {}
            self._message(self.values_message, str(err))
        if not base:
            self.base_table.content = (
                f"<p style='font-size:12px'>Family <b>{escape(self.family.value)}</b>: the lines give every "
                "parameter it reads (a missing one is refused, naming it and listing the family's names). "
                "Start from one of its ships to see its table.</p>"
            )
            return
        if fetch or self.shown_base is None or self.shown_base.id != base:
            try:
                self.shown_base = self.api.vessel(base)
            except ApiError as err:
                self.ctx.notices.failed(err, refused="The starting ship could not be read")
                return
        self.base_table.content = model_doc.table_html(self.shown_base.parameters, edits)

    shown_base: VesselDetail | None = None

    def _uploaded(self, file: viser.UploadedFile) -> None:
        try:
            table = parse_table(file.name, file.content)
        except ValueError as err:
            self._message(self.values_message, f"{file.name}: {err}")
            self.ctx.notices.error("The table was not loaded", f"{file.name}: {err}")
            return
        with quietly():
            self.mode.value = FROM_TABLE
            if table.name:
                self.name.value = table.name[:MAX_VESSEL_NAME]
            if table.base is not None:
                self.base.value = self._label(self._bases, table.base) or NO_BASE
            elif table.family is not None:
                self.base.value = NO_BASE
                if table.family in self._families:
                    self.family.value = table.family
            self.values.value = format_lines(table.parameters)
        self.table_extra = table.extra if table.base is None else {}
        self._show_mode()
        self._show_base()
        self.ctx.notices.info(
            "Table loaded",
            f"{file.name}: {len(table.parameters)} value{'' if len(table.parameters) == 1 else 's'}",
            auto_close_seconds=4,
        )

    @staticmethod
    def _message(handle: viser.GuiHtmlHandle, why: str) -> None:
        handle.content = html_message(why)
        handle.visible = bool(why)

    # --- the request ---------------------------------------------------------------------------------

    def body(self) -> dict[str, object]:
        """The POST /vessels body the tab shows; SettingsError names the field that is refused."""
        name = ship_name(str(self.name.value))
        if self.mode.value == FROM_PARTICULARS:
            return self.form.body(name)
        base = self._bases.get(self.base.value, "")
        return table_body(name, str(self.values.value), base, self.family.value, self.table_extra)

    def submit(self) -> StoredVessel | None:
        """Save the ship the tab shows (POST /vessels) and show the answer; None if refused."""
        self.save.disabled = True
        self._message(self.name_message, "")
        try:
            try:
                answer = self.api.create_vessel(self.body())
            except SettingsError as err:
                said = str(err) if err.field == "particulars" else self.ctx.notices.message(err)
                self.ctx.notices.error("Check the ship", said)
                self.result.content = "_Not saved: a field is refused (see beside it)._"
                return None
            except ApiError as err:
                self._show_refusal(err)
                return None
            if answer.delete_token:
                self.tokens[answer.id] = answer.delete_token
            self.saved = answer
            self.ctx.notices.clear_error()
            self.show_ship(answer, answer.warnings, answer.delete_token, fresh=True)
            self.set_vessels(self.on_stored())
            with quietly():
                self.stored.value = self._label(self._stored, answer.id) or self.stored.value
            self._show_token()
            return answer
        finally:
            self.save.disabled = False
            self.ctx.events.notify()

    def _show_refusal(self, err: ApiError) -> None:
        body = self.ctx.notices.failed(err, refused=REFUSED)
        self.result.content = f"_Not saved: {escape(body)}_"
        for e in err.errors:
            if self.form.show_refusal(e["field"].removeprefix("particulars."), e["message"]):
                continue  # beside the particular the backend names
            if e["field"].startswith(("parameters", "family", "base", "options")):
                self._message(self.values_message, f"{e['field']}: {e['message']}")
            elif e["field"] == "name":
                self._message(self.name_message, e["message"])

    def link(self, vessel_id: str) -> str:
        root = self.dashboard_url.rstrip("/") if self.dashboard_url else ""
        return f"{root}/?vessel={vessel_id}"

    def show_ship(
        self, detail: VesselDetail, warnings: list[str], token: str | None, fresh: bool = False
    ) -> None:
        """A stored ship: id, token, link, warnings and its whole table with every source."""
        self.shown = detail
        model = detail.model if isinstance(detail, StoredVessel) else detail.family
        url = self.link(detail.id)
        lines = [
            f"**{escape(detail.name)}** · `{detail.id}` · model `{model}`, family `{detail.family}`, "
            f"{detail.dof} DOF, {len(detail.parameters)} parameters",
            f"Link: [{url}]({url})",
        ]
        if token:
            lines.append(
                f"Delete token: `{token}`  \n**Keep it**: it is shown only now, and only it (or the "
                "admin) can delete this ship."
            )
        elif fresh:
            lines.append("_This ship was stored before (the same definition): its creator holds its token._")
        self.result.content = "\n\n".join(lines)
        if warnings:
            self.warnings.content = "**Warnings** (accepted, but outside a regression's data):\n" + "\n".join(
                f"- {escape(w)}" for w in warnings
            )
        else:
            self.warnings.content = "_No warnings._" if fresh else ""
        self.table.content = model_doc.table_html(detail.parameters, {})
        self.open_run.disabled = False

    def _open(self) -> None:
        if self.shown is not None:
            self.open_vessel(self.shown.id)

    # --- stored ships ----------------------------------------------------------------------------------

    def _show_token(self) -> None:
        vid = self._stored.get(self.stored.value)
        self.token.value = self.tokens.get(vid, "") if vid else ""
        self.delete.disabled = vid is None

    def _show_stored(self) -> None:
        self._show_token()
        vid = self._stored.get(self.stored.value)
        if vid is None:
            return
        try:
            detail = self.api.vessel(vid)
        except ApiError as err:
            self.ctx.notices.failed(err, refused="The stored ship could not be read")
            return
        self.show_ship(detail, [], self.tokens.get(vid))
        self.ctx.events.notify()

    def remove(self) -> bool:
        """Delete the chosen stored ship with the token shown; True if deleted."""
        vid = self._stored.get(self.stored.value)
        if vid is None:
            return False
        self.delete.disabled = True
        try:
            self.api.delete_vessel(vid, str(self.token.value).strip() or None)
        except ApiError as err:
            body = self.ctx.notices.failed(err, refused="The ship was not deleted")
            self.delete_message.content = f"_Not deleted: {escape(body)}_"
            self.delete.disabled = False
            self.ctx.events.notify()
            return False
        self.tokens.pop(vid, None)
        self.deleted.append(vid)
        self.delete_message.content = f"_Ship `{vid}` deleted: its link no longer opens it._"
        if self.shown is not None and self.shown.id == vid:
            self.result.content = f"_Ship `{vid}` deleted._"
            self.table.content = self.warnings.content = ""
            self.open_run.disabled = True
            self.shown = None
        self.set_vessels(self.on_stored())
        self.ctx.events.notify()
        return True


def build(
    ctx: Context,
    vessels: list[VesselSummary],
    dashboard_url: str | None,
    on_stored: Callable[[], list[VesselSummary]],
    open_vessel: Callable[[str], None],
) -> ShipPanel:
    return ShipPanel(ctx, vessels, dashboard_url, on_stored, open_vessel)
