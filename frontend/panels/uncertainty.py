"""Uncertainty tab (issue 17): a Monte Carlo study over the vessel's hydrodynamic coefficients, of the Run
tab's run (5/95 % bands on the plots and the track) or of the manoeuvre chosen in the Manoeuvres tab (each
metric's percentiles, P(pass) beside each IMO verdict, here and in the Manoeuvres tab). Small studies are
answered at once; large ones run as a job with a progress bar and a cancel button."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import viser

from frontend.figures.uncertainty import manoeuvre_markdown, simulation_markdown
from frontend.panels import Context
from frontend.panels.fields import NumberField, refused
from frontend.panels.job import JobControls, add_job_controls
from frontend.state import Settings, UncertaintySettings, uncertainty_request
from frontend.state import events as ev
from shared_models.uncertainty import MAX_SAMPLES, UncertaintyJob, UncertaintyResponse

TARGETS = {"The Run tab's run": "run", "The Manoeuvres tab's manoeuvre": "manoeuvre"}


@dataclass
class UncertaintyPanel(JobControls):
    target: viser.GuiDropdownHandle[str]
    percent: NumberField  # typed and checked, never clamped (frontend.panels.fields)
    distribution: viser.GuiDropdownHandle[str]
    samples: NumberField
    seed: NumberField
    run: viser.GuiButtonHandle
    cancel: viser.GuiButtonHandle
    progress: viser.GuiProgressBarHandle
    text: viser.GuiMarkdownHandle
    running: ClassVar[str] = "Running the study"

    def settings(self) -> UncertaintySettings:
        return UncertaintySettings(
            percent=float(self.percent.value),
            distribution="uniform" if self.distribution.value == "uniform" else "normal",
            samples=int(self.samples.value),
            seed=int(self.seed.value),
            target="manoeuvre" if TARGETS.get(self.target.value) == "manoeuvre" else "run",
        )

    def show_progress(self, job: UncertaintyJob) -> None:
        self.show_fraction(
            job.progress,
            f"Running the study: {job.samples_done} of {job.samples} samples ({job.progress:.0%})",
        )

    def fields(self) -> dict[str, str]:
        return {
            "samples": self.samples.label,
            "seed": self.seed.label,
            "spread": self.percent.label,
            "spread.percent": self.percent.label,
            "spread.distribution": self.distribution.label,
            "manoeuvre": self.target.label,
        }


def build(
    ctx: Context,
    read: Callable[[], Settings],
    manoeuvre: Callable[[], tuple[str, str, float, float]],
) -> UncertaintyPanel:
    """``read()``: the Run tab's settings; ``manoeuvre()``: the Manoeuvres tab's choice (kind, side, rudder,
    heading)."""
    gui = ctx.gui
    gui.add_markdown(
        "Monte Carlo over the vessel's hydrodynamic coefficients (every non-zero one of the sway, roll and "
        "yaw equations), each scaled by its own random factor. With the Run tab's vessel, speed, steering, "
        "parameter changes and environment."
    )
    target = gui.add_dropdown("Study of", options=tuple(TARGETS), initial_value=next(iter(TARGETS)))
    percent = NumberField(gui, "Spread (%)", 10.0, 0.1, 100.0, unit="%")
    distribution = gui.add_dropdown("Distribution", options=("normal", "uniform"), initial_value="normal")
    samples = NumberField(gui, "Samples", 100, 1, MAX_SAMPLES, integer=True)
    seed = NumberField(gui, "Seed", 1, 0, None, integer=True)
    run, cancel, progress = add_job_controls(gui, "Run uncertainty study", viser.Icon.PLAYER_PLAY)
    text = gui.add_markdown(
        "_Normal: the spread is one standard deviation; uniform: the half-width. A draw outside a "
        "parameter's admissible range is redrawn, never clipped._"
    )
    panel = UncertaintyPanel(target, percent, distribution, samples, seed, run, cancel, progress, text)
    ctx.notices.name_fields(panel.fields)
    st, events = ctx.state, ctx.events

    @run.on_click
    def _(_: viser.GuiEvent) -> None:
        if (why := refused((panel.percent, panel.samples, panel.seed))) is not None:
            ctx.notices.error("Check the controls", why)
            return
        u = panel.settings()
        ctx.worker.uncertainty(
            lambda: uncertainty_request(read(), u, manoeuvre() if u.target == "manoeuvre" else None)
        )

    @cancel.on_click
    def _(_: viser.GuiEvent) -> None:
        ctx.worker.cancel_uncertainty()

    def on_answer(resp: UncertaintyResponse) -> None:
        req = st.uncertainty_request
        if req is None:
            return
        if resp.kind == "manoeuvre":
            text.content = manoeuvre_markdown(resp, req)
        else:
            text.content = simulation_markdown(resp, req, st.bands() is not None)
        events.emit(ev.OverlaysChanged())  # the plots and the track draw the bands (or stop drawing old ones)

    events.on(ev.UncertaintyStarted, lambda _: panel.busy(True))
    events.on(ev.UncertaintyProgress, lambda e: panel.show_progress(e.job))
    events.on(ev.UncertaintyAnswer, lambda e: on_answer(e.response))
    events.on(ev.UncertaintyFailed, lambda e: setattr(text, "content", f"⚠ {e.body}"))
    events.on(ev.UncertaintyDone, lambda _: panel.busy(False))
    return panel
