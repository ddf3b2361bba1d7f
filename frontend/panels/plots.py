"""Plots tab: the time histories (uPlot) with the baseline and linear overlays and the playback marker, and
the track (Plotly). Data and figures from :mod:`frontend.figures.timeseries`."""

from __future__ import annotations

import numpy as np
import viser
import viser.uplot as up

from frontend.figures.timeseries import (
    LINEAR_HELD,
    PLOTS,
    absent_note,
    overlays,
    plot_data,
    scales_for,
    series_for,
    track_figure,
)
from frontend.panels import Context
from frontend.state import Run, SessionState


class Plots:
    def __init__(self, ctx: Context) -> None:
        gui = ctx.gui
        self.client = ctx.client
        self.state = ctx.state
        self.uplots: dict[str, viser.GuiUplotHandle] = {}
        self.notes: dict[str, viser.GuiMarkdownHandle] = {}
        for key, title, spec in PLOTS:
            n = 1 + len(spec) + 1
            self.notes[key] = gui.add_markdown("", visible=False)
            self.uplots[key] = gui.add_uplot(
                data=tuple(np.zeros(2) for _ in range(n)),
                series=series_for(key),
                title=title,
                scales={"x": up.Scale(time=False)},
                axes=(up.Axis(label="t (s)"), up.Axis(label=title.split(" (")[-1].split(",")[0].rstrip(")"))),
                aspect=2.2,
            )
        self.track = gui.add_plotly(track_figure(Run(np.zeros(0), {}), None, None, None), aspect=1.0)
        ctx.events.on("overlays", self.refresh)

    def _runs(self) -> tuple[Run | None, Run | None, Run | None]:
        st: SessionState = self.state
        with st.lock:
            return st.current_run, st.baseline, st.linear_run

    def show(self, marker_time: float | None) -> None:
        """Every time-history plot of the current run and its overlays, the marker at ``marker_time``."""
        current, baseline, linear = self._runs()
        if current is None:
            return
        with self.client.atomic():  # a plot's series and data change together
            for key, handle in self.uplots.items():
                note = absent_note(current, key)
                if linear is not None and key in LINEAR_HELD:
                    u = linear.series.get("surge_m_s")
                    held = f" at {float(u[0]):.2f} m/s" if u is not None and u.size else ""
                    note = (note + "  \n" if note else "") + (
                        f"_Linear overlay not drawn: {LINEAR_HELD[key]}{held} (held constant, not a result)._"
                    )
                if self.notes[key].content != note:
                    self.notes[key].content = note
                    self.notes[key].visible = bool(note)
                data = plot_data(current, baseline, linear, key, marker_time)
                series = series_for(key, *overlays(key, baseline, linear))
                if len(handle.series) != len(series) or handle.series != series:
                    handle.series = series
                handle.scales = scales_for(data)
                handle.data = data

    def show_track(self) -> None:
        current, baseline, linear = self._runs()
        if current is None:
            return
        self.track.figure = track_figure(current, baseline, linear, self.state.playback.time_s)

    def refresh(self) -> None:
        self.show(self.state.playback.time_s)
        self.show_track()
