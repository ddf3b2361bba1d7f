"""Linear model tab: the linearisation's summary and the Bode plots of δ→φ and δ→ψ."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser
import viser.uplot as up

from frontend.figures.linear import BODE_X, bode_plots, summary
from frontend.panels import Context
from shared_models.linearization import LinearizationResponse


@dataclass
class LinearPanel:
    text: viser.GuiMarkdownHandle
    note: viser.GuiMarkdownHandle
    magnitude: viser.GuiUplotHandle
    phase: viser.GuiUplotHandle

    def show(self, lin: LinearizationResponse) -> None:
        self.text.content = summary(lin)
        mag, phase, mag_scales, phase_scales, note = bode_plots(lin)
        self.note.content = note
        self.magnitude.scales, self.magnitude.data = mag_scales, mag
        self.phase.scales, self.phase.data = phase_scales, phase


def build(ctx: Context) -> LinearPanel:
    gui = ctx.gui
    text = gui.add_markdown("_Linearising…_")
    note = gui.add_markdown("")
    series = (
        up.Series(label="ω (rad/s)"),
        up.Series(label="δ→φ", stroke="#1f77b4", width=2),
        up.Series(label="δ→ψ", stroke="#2ca02c", width=2),
    )
    zeros = (np.array([1e-3, 10.0]), np.zeros(2), np.zeros(2))
    magnitude = gui.add_uplot(
        data=zeros, series=series, scales=BODE_X, title="Bode magnitude (dB, per rad)", aspect=2.0
    )
    phase = gui.add_uplot(data=zeros, series=series, scales=BODE_X, title="Bode phase (deg)", aspect=2.0)
    panel = LinearPanel(text, note, magnitude, phase)

    def on_run() -> None:
        lin = ctx.state.linearization
        if lin is not None:
            panel.show(lin)

    ctx.events.on("run", on_run)
    return panel
