"""Sensitivity tab (P&B section 8.2): the study as a job with a progress bar and a cancel button, the
chart and table of J_roll and J_steering per parameter, and a row of buttons per top parameter that loads
one change, under the study's test, as the Run tab's what-if run. Texts and figures from
:mod:`frontend.figures.sensitivity`."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import plotly.graph_objects as go
import viser

from frontend.figures.sensitivity import (
    BAR_ROWS,
    LABEL_TESTS,
    TESTS,
    bar_label,
    bar_layout,
    chart_aspect,
    figure,
    row_for,
    table_markdown,
)
from frontend.panels import Context
from frontend.panels.job import JobControls, add_job_controls
from frontend.state import Settings, parse_changes, sensitivity_request, what_if, what_if_changes
from frontend.state import events as ev
from shared_models.sensitivity import SensitivityJob, SensitivityResponse


@dataclass
class SensitivityPanel(JobControls):
    changes: viser.GuiTextHandle
    test: viser.GuiDropdownHandle[str]
    run: viser.GuiButtonHandle
    cancel: viser.GuiButtonHandle
    progress: viser.GuiProgressBarHandle
    text: viser.GuiMarkdownHandle
    plot: viser.GuiPlotlyHandle
    bars: list[viser.GuiButtonGroupHandle]
    loaded: viser.GuiMarkdownHandle  # what the last bar click loaded into the Run tab, and what it changed
    running: ClassVar[str] = "Running the study"

    def selected_test(self) -> str:
        return LABEL_TESTS[self.test.value]

    def show_progress(self, job: SensitivityJob) -> None:
        self.show_fraction(
            job.progress, f"Running the study: {job.runs_done} of {job.runs} runs ({job.progress:.0%})"
        )

    def show(self, resp: SensitivityResponse, test: str) -> list[tuple[str, list[float]]]:
        """Table, chart and clickable bars for ``test``; returns what each bar row holds."""
        self.text.content = table_markdown(resp, test)
        self.plot.aspect = chart_aspect(resp, test)
        self.plot.figure = figure(resp, test)
        layout = bar_layout(resp, test, len(self.bars))
        for i, group in enumerate(self.bars):
            if i >= len(layout):
                group.visible = False
                continue
            name, changes = layout[i]
            group.label = f"{i + 1}. {name}"
            group.options = tuple(bar_label(row_for(resp, test, name, c)) for c in changes)
            group.visible = True
        return layout


def build(ctx: Context, read: Callable[[], Settings], load: Callable[[Settings], None]) -> SensitivityPanel:
    """``read()``: the Run tab's settings; ``load(settings)``: make a what-if the Run tab's run."""
    gui = ctx.gui
    gui.add_markdown(
        "Each hydrodynamic coefficient changed alone (P&B 8.2), at the Run tab's vessel and speed. "
        "J (eqs. 57-58): the change of the roll (p, φ) and sway-yaw (v, r) energy, in percent."
    )
    changes = gui.add_text("Changes (%)", initial_value="-50, -10, 10, 50")
    test = gui.add_dropdown("Show test", options=tuple(TESTS.values()), initial_value=TESTS["step"])
    run, cancel, progress = add_job_controls(gui, "Run study", viser.Icon.CHART_BAR)
    text = gui.add_markdown("_No study yet._")
    plot = gui.add_plotly(go.Figure(), aspect=0.9)
    bars = [gui.add_button_group(f"{i + 1}.", options=("–",), visible=False) for i in range(BAR_ROWS)]
    loaded = gui.add_markdown("")
    sp = SensitivityPanel(changes, test, run, cancel, progress, text, plot, bars, loaded)
    ctx.notices.name_fields(lambda: {"changes_percent": changes.label})
    st, events, worker = ctx.state, ctx.events, ctx.worker

    def show(resp: SensitivityResponse) -> None:
        st.study_bars = sp.show(resp, sp.selected_test())

    @sp.run.on_click
    def _(_: viser.GuiEvent) -> None:
        worker.study(lambda: sensitivity_request(read(), parse_changes(sp.changes.value)))

    @sp.cancel.on_click
    def _(_: viser.GuiEvent) -> None:
        worker.cancel_study()

    @sp.test.on_update
    def _(_: viser.GuiEvent) -> None:
        if st.study is not None:
            show(st.study)

    for i, group in enumerate(sp.bars):

        def clicked(_: viser.GuiEvent, i: int = i) -> None:
            """A click on a bar of row ``i``: that parameter change, under the study's test, becomes the
            what-if run of the Run tab."""
            label = str(sp.bars[i].value)
            options = list(sp.bars[i].options)
            if i >= len(st.study_bars) or st.study is None or label not in options:
                return
            name, row_changes = st.study_bars[i]
            change = row_changes[options.index(label)]
            before = read()
            settings = what_if(st.settings, sp.selected_test(), name, change)
            load(settings)
            changed = what_if_changes(before, settings)
            test = sp.selected_test()
            note = (
                " (the autopilot designed for the changed model; the study sails every change with the "
                "nominal model's design)"
                if test == "course_change"
                else ""
            )
            said = f" The Run tab's {changed}." if changed else ""
            ctx.notices.info(
                "What-if loaded",
                f"{name} {change:+g} % under the {test} test{note}.{said}",
                auto_close_seconds=10 if changed else 4,
            )
            sp.loaded.content = f"_Loaded into the Run tab: {name} {change:+g} %.{said}_"

        group.on_click(clicked)

    events.on(ev.SensitivityStarted, lambda _: sp.busy(True))
    events.on(ev.SensitivityProgress, lambda e: sp.show_progress(e.job))
    events.on(ev.SensitivityAnswer, lambda e: show(e.response))
    events.on(ev.SensitivityFailed, lambda e: setattr(sp.text, "content", f"⚠ {e.body}"))
    events.on(ev.SensitivityDone, lambda _: sp.busy(False))
    return sp
