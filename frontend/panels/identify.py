"""Identify tab (issue 27): fit a ship's coefficients to trial records (``POST /identifications``).

A record is an uploaded CSV (the service's own CSV columns: ``time_s``, ``rudder_deg``, ``heading_deg``
or ``yaw_rate_deg_s``...) or the Run tab's run as the service's CSV download writes it, so a student can
try it without a file (change a coefficient in the Run tab, then find it again here); a validation CSV is
predicted, not fitted. The base ship follows the Run tab's vessel until another is picked; the
parameters are ticked (the base's hydrodynamic coefficients, and in a closed folder the others it uses),
or suggested by the sensitivity study (``parameters`` null: the answer ticks the ones chosen). The fit
runs as a job with a progress bar and Cancel; then every record and the fitted model on every measured
channel, the estimates with their intervals, the correlation as a heat map, the warnings, the
validation, and the identified ship, which opens in the Run tab. Texts and figures from
:mod:`frontend.figures.identification`."""

from __future__ import annotations

import csv
import io
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import ClassVar

import plotly.graph_objects as go
import viser

from frontend.figures import identification as fig
from frontend.panels import Context
from frontend.panels.job import JobControls, add_job_controls
from frontend.quiet import is_quiet, quietly
from frontend.state import Settings, SettingsError, describe
from frontend.state import events as ev
from shared_models import VesselDetail
from shared_models.common import MAX_NAME_LENGTH
from shared_models.identification import (
    IdentificationJob,
    IdentificationRequest,
    IdentificationResponse,
    RecordSpec,
)

SOURCES = {"The Run tab's run": "run", "An uploaded CSV": "upload"}
MAX_PLOTS = 4  # overlays shown (records, then validation records)
SKIPPED_GROUPS = ("steering",)  # the measured rudder drives the model: its steering machine is not used


def choosable(detail: VesselDetail) -> tuple[list[str], list[str]]:
    """(hydrodynamic coefficients, other parameters) that an identification can estimate on ``detail``:
    used by its model, not derived from others, not zero in the base (a factor on zero changes nothing)."""
    hydro, other = [], []
    for p in detail.parameters:
        if p.unused or p.derived or p.value == 0.0 or p.group in SKIPPED_GROUPS:
            continue
        (hydro if p.group == "hydrodynamic" else other).append(p.name)
    return hydro, other


def file_note(name: str, content: bytes) -> str:
    """What an uploaded file holds, at a glance (its name, rows and columns); the backend checks it."""
    try:
        text = content.decode("utf-8-sig")
    except UnicodeDecodeError:
        return f"⚠ **{name}** is not UTF-8 text: a record is CSV text."
    rows = [r for r in csv.reader(io.StringIO(text)) if any(c.strip() for c in r)]
    if not rows:
        return f"⚠ **{name}** is empty."
    return f"📄 **{name}**: {len(rows) - 1} rows; columns {', '.join(f'`{c.strip()}`' for c in rows[0])}"


@dataclass
class Upload:
    """A file the user uploaded (its name and text), or none."""

    name: str = ""
    text: str | None = None

    def spec(self, where: str) -> RecordSpec:
        if self.text is None:
            raise SettingsError("upload a CSV file first", where)
        return RecordSpec(label=self.name[:MAX_NAME_LENGTH], csv=self.text)

    @staticmethod
    def of(file: viser.UploadedFile) -> Upload:
        try:
            return Upload(file.name, file.content.decode("utf-8-sig"))
        except UnicodeDecodeError:
            return Upload(file.name, None)


@dataclass
class IdentifyPanel(JobControls):
    gui: viser.GuiApi
    source: viser.GuiDropdownHandle[str]
    upload: viser.GuiUploadButtonHandle
    record_note: viser.GuiMarkdownHandle
    validation_upload: viser.GuiUploadButtonHandle
    validation_clear: viser.GuiButtonHandle
    validation_note: viser.GuiMarkdownHandle
    base: viser.GuiDropdownHandle[str]
    suggested: viser.GuiCheckboxHandle
    bias: viser.GuiCheckboxHandle
    hydro_folder: viser.GuiFolderHandle
    other_folder: viser.GuiFolderHandle
    save_as: viser.GuiTextHandle
    run: viser.GuiButtonHandle
    cancel: viser.GuiButtonHandle
    progress: viser.GuiProgressBarHandle
    text: viser.GuiMarkdownHandle
    estimates: viser.GuiMarkdownHandle
    heat: viser.GuiPlotlyHandle
    warnings: viser.GuiMarkdownHandle
    why_folder: viser.GuiFolderHandle
    why: viser.GuiMarkdownHandle
    plots: list[viser.GuiPlotlyHandle]
    validation: viser.GuiMarkdownHandle
    ship: viser.GuiMarkdownHandle
    open: viser.GuiButtonHandle
    boxes: dict[str, viser.GuiCheckboxHandle] = field(default_factory=dict)
    record: Upload = field(default_factory=Upload)
    held_out: Upload = field(default_factory=Upload)
    base_id: str = ""  # the ship whose parameters the boxes list
    ship_id: str | None = None  # the identified ship of the last answer
    running: ClassVar[str] = "Fitting"

    # --- what the user chose ------------------------------------------------------------------------

    def parameters(self) -> list[str] | None:
        """The ticked parameters; None: the ones the sensitivity study suggests."""
        if self.suggested.value:
            return None
        chosen = [n for n, box in self.boxes.items() if box.value]
        if not chosen:
            raise SettingsError("tick at least one parameter, or 'Suggested by sensitivity'", "parameters")
        return chosen

    def request(
        self, read: Callable[[], Settings], run_csv: Callable[[Settings], str]
    ) -> IdentificationRequest:
        """The identification the controls show (on the worker's thread: the Run tab's run is fetched as
        its CSV here)."""
        if SOURCES[self.source.value] == "run":
            settings = read()
            record = RecordSpec(
                label=f"Run tab: {describe(settings)}"[:MAX_NAME_LENGTH], csv=run_csv(settings)
            )
        else:
            record = self.record.spec("records.0.csv")
        validation = [self.held_out.spec("validation.0.csv")] if self.held_out.text is not None else []
        name = self.save_as.value.strip()
        return IdentificationRequest(
            vessel=self.base.value,
            parameters=self.parameters(),
            records=[record],
            validation=validation,
            save_as=name[:MAX_NAME_LENGTH] or None,
            rudder_bias=self.bias.value,
            mode="job",  # a job always: its progress is shown and Cancel works
        )

    # --- drawing --------------------------------------------------------------------------------------

    def show_parameters(self, detail: VesselDetail) -> None:
        """The boxes list ``detail``'s parameters (the ticks of names it also has are kept)."""
        if detail.id == self.base_id and self.boxes:
            return
        ticked = {n for n, b in self.boxes.items() if b.value}
        for box in self.boxes.values():
            box.remove()
        self.boxes = {}
        hydro, other = choosable(detail)
        for folder, names in ((self.hydro_folder, hydro), (self.other_folder, other)):
            with folder:
                for n in names:
                    self.boxes[n] = self.gui.add_checkbox(n, initial_value=n in ticked)
        self.base_id = detail.id
        self.show_suggested()

    def show_suggested(self) -> None:
        for box in self.boxes.values():
            box.disabled = bool(self.suggested.value)

    def show_progress(self, job: IdentificationJob) -> None:
        self.show_fraction(job.progress, f"Fitting: {job.progress:.0%} of the usual model runs")

    def show_failure(self, body: str, errors: tuple[tuple[str, str], ...]) -> None:
        """The refusal in the status text, and each field's message beside the upload it is about."""
        self.text.content = f"⚠ {body}"
        about_record = [f"⚠ **{f}**: {m}" for f, m in errors if f.startswith("records")]
        about_validation = [f"⚠ **{f}**: {m}" for f, m in errors if f.startswith("validation")]
        if about_record:
            self.record_note.content = "  \n".join(about_record)
        if about_validation:
            self.validation_note.content = "  \n".join(about_validation)

    def show(self, resp: IdentificationResponse, req: IdentificationRequest) -> None:
        self.text.content = fig.summary_markdown(resp)
        self.estimates.content = fig.estimates_markdown(resp)
        n = len(resp.correlation.parameters)
        self.heat.aspect = min(1.2, 0.55 + 0.08 * n)
        self.heat.figure = fig.heat_map(resp)
        self.heat.visible = True
        self.warnings.content = fig.warnings_markdown(resp)
        self.why.content = fig.selection_markdown(resp)
        self.why_folder.visible = resp.selection is not None
        overlays = fig.records_of(req, resp)
        for i, plot in enumerate(self.plots):
            if i < len(overlays):
                _, figure, aspect = overlays[i]
                plot.aspect = aspect
                plot.figure = figure
                plot.visible = True
            else:
                plot.visible = False
        self.validation.content = fig.validation_markdown(resp)
        self.ship_id = resp.vessel_id
        if resp.vessel_id is None:
            self.ship.content = "**Identified ship:** not stored (see the warnings)."
            self.open.disabled = True
        else:
            named = f" “{req.save_as}”" if req.save_as else ""
            self.ship.content = (
                f"**Identified ship{named}:** `{resp.vessel_id}` — {resp.vessel} with the estimates, stored "
                "(usable wherever a vessel id is)."
            )
            self.open.disabled = False
            if resp.vessel_id not in self.base.options:
                with quietly():
                    self.base.options = [*self.base.options, resp.vessel_id]
        if resp.selection is not None:  # tick the suggested ones
            for name, box in self.boxes.items():
                box.value = name in resp.selection.parameters


def build(
    ctx: Context,
    vessel_ids: list[str],
    read: Callable[[], Settings],
    open_vessel: Callable[[str], None],
) -> IdentifyPanel:
    """``vessel_ids``: the base ships to pick from; ``read()``: the Run tab's settings; ``open_vessel(id)``:
    put a ship in the Run tab's picker and run it."""
    gui = ctx.gui
    gui.add_markdown(
        "Fit the ship's coefficients to what a ship did (output-error least squares: the model driven by "
        "the record's **measured rudder**). A record is a CSV with the service's columns: `time_s`, "
        "`rudder_deg`, and `heading_deg` or `yaw_rate_deg_s` (more are fitted when present). No file? "
        "Change a coefficient in the Run tab and identify its run."
    )
    with gui.add_folder("Records"):
        source = gui.add_dropdown("Record", options=tuple(SOURCES), initial_value=next(iter(SOURCES)))
        upload = gui.add_upload_button("Upload record CSV", icon=viser.Icon.UPLOAD, mime_type=".csv,text/csv")
        record_note = gui.add_markdown("_No file uploaded: the Run tab's run is the record._")
        validation_upload = gui.add_upload_button(
            "Upload validation CSV", icon=viser.Icon.UPLOAD, mime_type=".csv,text/csv"
        )
        validation_clear = gui.add_button("No validation record", icon=viser.Icon.X, disabled=True)
        validation_note = gui.add_markdown("_Validation (optional): a held-out record, predicted only._")
    with gui.add_folder("Ship and parameters"):
        base = gui.add_dropdown("Base ship", options=vessel_ids, initial_value=ctx.state.settings.vessel)
        suggested = gui.add_checkbox(
            "Suggested by sensitivity",
            initial_value=True,
            hint="The most influential parameters for these records by the sensitivity study's measure "
            "(P&B eqs. 57-58); the answer ticks them and says why.",
        )
        hydro_folder = gui.add_folder("Hydrodynamic coefficients", expand_by_default=True)
        other_folder = gui.add_folder("Other parameters", expand_by_default=False)
        bias = gui.add_checkbox(
            "Estimate a rudder bias",
            initial_value=False,
            hint="A constant rudder offset per record, fitted too: for a ship that needs some rudder to go "
            "straight (a propeller's side force) or a rudder sensor that reads off.",
        )
        save_as = gui.add_text("Save as", initial_value="", hint="The identified ship's name (optional).")
    run, cancel, progress = add_job_controls(gui, "Identify", viser.Icon.PLAYER_PLAY)
    text = gui.add_markdown("_No identification yet._")
    ship = gui.add_markdown("")
    open_button = gui.add_button("Open in Run tab", icon=viser.Icon.SHIP, disabled=True)
    estimates = gui.add_markdown("")
    heat = gui.add_plotly(go.Figure(), aspect=0.8, visible=False)
    warnings = gui.add_markdown("")
    with gui.add_folder("Why these parameters", expand_by_default=False, visible=False) as why_folder:
        why = gui.add_markdown("")
    plots = [gui.add_plotly(go.Figure(), aspect=1.0, visible=False) for _ in range(MAX_PLOTS)]
    validation = gui.add_markdown("")
    panel = IdentifyPanel(
        gui=gui,
        source=source,
        upload=upload,
        record_note=record_note,
        validation_upload=validation_upload,
        validation_clear=validation_clear,
        validation_note=validation_note,
        base=base,
        suggested=suggested,
        bias=bias,
        hydro_folder=hydro_folder,
        other_folder=other_folder,
        save_as=save_as,
        run=run,
        cancel=cancel,
        progress=progress,
        text=text,
        estimates=estimates,
        heat=heat,
        warnings=warnings,
        why_folder=why_folder,
        why=why,
        plots=plots,
        validation=validation,
        ship=ship,
        open=open_button,
    )
    ctx.notices.name_fields(
        lambda: {"records": "Record CSV", "validation": "Validation CSV", "save_as": save_as.label}
    )
    st, events, worker = ctx.state, ctx.events, ctx.worker

    @upload.on_upload
    def _(_: viser.GuiEvent) -> None:
        panel.record = Upload.of(upload.value)
        record_note.content = file_note(upload.value.name, upload.value.content)
        source.value = "An uploaded CSV"

    @validation_upload.on_upload
    def _(_: viser.GuiEvent) -> None:
        panel.held_out = Upload.of(validation_upload.value)
        validation_note.content = file_note(validation_upload.value.name, validation_upload.value.content)
        validation_clear.disabled = panel.held_out.text is None

    @validation_clear.on_click
    def _(_: viser.GuiEvent) -> None:
        panel.held_out = Upload()
        validation_note.content = "_No validation record._"
        validation_clear.disabled = True

    @source.on_update
    def _(_: viser.GuiEvent) -> None:
        if SOURCES[source.value] == "run":
            record_note.content = "_The Run tab's run is the record (its CSV download, as it is)._"
        elif panel.record.text is None:
            record_note.content = "_Upload a record CSV._"

    @base.on_update
    def _(_: viser.GuiEvent) -> None:
        if is_quiet():
            return
        if st.detail is not None and st.detail.id == base.value:
            panel.show_parameters(st.detail)
        else:
            worker.identify_base(base.value)

    @suggested.on_update
    def _(_: viser.GuiEvent) -> None:
        panel.show_suggested()

    @run.on_click
    def _(_: viser.GuiEvent) -> None:
        if SOURCES[source.value] == "run":
            record_note.content = "_The Run tab's run is the record (its CSV download, as it is)._"
        elif panel.record.text is not None:
            record_note.content = file_note(panel.record.name, panel.record.text.encode())
        worker.identify(lambda: panel.request(read, worker.run_csv))

    @cancel.on_click
    def _(_: viser.GuiEvent) -> None:
        worker.cancel_identification()

    @open_button.on_click
    def _(_: viser.GuiEvent) -> None:
        if panel.ship_id is not None:
            open_vessel(panel.ship_id)
            ctx.notices.info(
                "Opened in the Run tab",
                f"{panel.ship_id}, the identified ship, is the Run tab's vessel now",
                auto_close_seconds=4,
            )

    def follow_run_tab(detail: VesselDetail) -> None:
        """The base ship is the Run tab's vessel, until another is picked here."""
        with quietly():
            if detail.id not in base.options:
                base.options = [*base.options, detail.id]
            base.value = detail.id
        panel.show_parameters(detail)

    events.on(ev.VesselLoaded, lambda e: follow_run_tab(e.detail))
    events.on(ev.IdentificationBase, lambda e: panel.show_parameters(e.detail))
    events.on(ev.IdentificationStarted, lambda _: panel.busy(True))
    events.on(ev.IdentificationProgress, lambda e: panel.show_progress(e.job))
    events.on(ev.IdentificationAnswer, lambda e: panel.show(e.response, e.request))
    events.on(ev.IdentificationFailed, lambda e: panel.show_failure(e.body, e.errors))
    events.on(ev.IdentificationDone, lambda _: panel.busy(False))
    return panel
