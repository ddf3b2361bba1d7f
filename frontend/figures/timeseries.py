"""Time-history plot data (uPlot) with baseline and linear overlays and a playback marker; the track
figure (Plotly). Pure functions, tested without a browser; ``frontend.panels.plots`` shows them."""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go
import viser.uplot as up

from frontend.state import Run

MAX_POINTS = 750

# (key, title, [(series name in the API, legend label)])
PLOTS: tuple[tuple[str, str, tuple[tuple[str, str], ...]], ...] = (
    ("heel", "Heel φ (deg, + = starboard down)", (("heel_deg", "φ"),)),
    ("heading", "Heading ψ (deg, unwrapped)", (("heading_deg", "ψ"),)),
    ("roll_rate", "Roll rate p (deg/s)", (("roll_rate_deg_s", "p"),)),
    ("yaw_rate", "Yaw rate r (deg/s, − = to port)", (("yaw_rate_deg_s", "r"),)),
    ("rudder", "Rudder δ (deg, + = port)", (("rudder_deg", "δ"), ("rudder_command_deg", "δ command"))),
    ("speed", "Speed U (m/s)", (("speed_m_s", "U"),)),
)
# What a run without a series lacks, said plainly instead of a flat line of zeros.
ABSENT = {
    "heel_deg": "no roll DOF in this model",
    "roll_rate_deg_s": "no roll DOF in this model",
    "speed_m_s": "no surge/sway DOF in this model (yaw only: the track runs at the approach speed)",
}
COLORS = ("#1f77b4", "#9467bd")
BASELINE = "#888888"
LINEAR = "#ff7f0e"
MARKER = "#d62728"


def absent_note(run: Run, key: str) -> str:
    """'' if ``run`` has plot ``key``'s main series, else the sentence saying why it has none."""
    spec = next(p for p in PLOTS if p[0] == key)
    name = spec[2][0][0]
    if name in run.series:
        return ""
    return f"**{spec[1].split(' (')[0]}: {ABSENT.get(name, 'not in this model')}.**"


def stride(n: int, max_points: int = MAX_POINTS) -> int:
    return max(1, int(np.ceil(n / max_points)))


def on_grid(run: Run | None, name: str, t: np.ndarray) -> np.ndarray:
    """``run``'s series on the time grid ``t`` (NaN outside its span or if absent)."""
    if run is None or name not in run.series or run.time_s.size < 2:
        return np.full(t.size, np.nan)
    return np.interp(t, run.time_s, run.series[name], left=np.nan, right=np.nan)


# The linear model holds the surge speed u constant: its speed hypot(u, v) only grows with v, an artefact a
# student would read as a result, so its overlay is not drawn there.
LINEAR_HELD = {"speed": "the linear model holds the surge speed u constant"}


def overlays(key: str, baseline: Run | None, linear: Run | None) -> tuple[bool, bool]:
    """Which overlays plot ``key`` draws: (baseline, linear). Only those get a legend entry."""
    spec = next(p for p in PLOTS if p[0] == key)
    first = spec[2][0][0]
    return (
        baseline is not None and first in baseline.series,
        linear is not None and first in linear.series and key not in LINEAR_HELD,
    )


def plot_data(
    current: Run, baseline: Run | None, linear: Run | None, key: str, marker_time: float | None
) -> tuple[np.ndarray, ...]:
    """(t, current series..., [baseline], [linear], marker) for plot ``key``, downsampled; an overlay only
    if drawn (:func:`overlays`), so the columns match :func:`series_for`."""
    spec = next(p for p in PLOTS if p[0] == key)
    k = stride(current.time_s.size)
    t = current.time_s[::k]
    cols: list[np.ndarray] = [t]
    for name, _ in spec[2]:
        cols.append(current.series.get(name, np.full(current.time_s.size, np.nan))[::k])
    first = spec[2][0][0]
    show_baseline, show_linear = overlays(key, baseline, linear)
    if show_baseline:
        cols.append(on_grid(baseline, first, t))
    if show_linear:
        cols.append(on_grid(linear, first, t))
    marker = np.full(t.size, np.nan)
    if marker_time is not None and t.size:
        i = int(np.clip(np.searchsorted(t, marker_time), 0, t.size - 1))
        marker[i] = cols[1][i]
    cols.append(marker)
    return tuple(np.asarray(c, dtype=np.float64) for c in cols)


def y_range(data: tuple[np.ndarray, ...]) -> tuple[float, float]:
    """The y range over the finite values of every series, padded 5 %. uPlot's own auto-range turns NaN
    (an absent overlay, the marker's empty samples) into an empty chart, so the range is set here."""
    values = np.concatenate([c[np.isfinite(c)] for c in data[1:]]) if len(data) > 1 else np.zeros(0)
    if values.size == 0:
        return (-1.0, 1.0)
    lo, hi = float(values.min()), float(values.max())
    pad = 0.05 * (hi - lo) if hi > lo else max(1.0, abs(hi)) * 0.1
    return (lo - pad, hi + pad)


def scales_for(data: tuple[np.ndarray, ...]) -> dict[str, up.Scale]:
    t = data[0]
    x = (float(t[0]), float(t[-1])) if t.size > 1 and t[-1] > t[0] else (0.0, 1.0)
    return {"x": up.Scale(time=False, auto=False, range=x), "y": up.Scale(auto=False, range=y_range(data))}


def series_for(key: str, baseline: bool = False, linear: bool = False) -> tuple[up.Series, ...]:
    """The uPlot series of plot ``key``, with the overlays drawn (legends list only what is shown)."""
    spec = next(p for p in PLOTS if p[0] == key)
    out: list[up.Series] = [up.Series(label="t (s)")]
    for i, (_, label) in enumerate(spec[2]):
        s = up.Series(label=label, stroke=COLORS[i], width=2)
        if i > 0:
            s["dash"] = (6, 4)
        out.append(s)
    if baseline:
        out.append(up.Series(label="baseline", stroke=BASELINE, width=1.5, dash=(4, 4)))
    if linear:
        out.append(up.Series(label="linear", stroke=LINEAR, width=1.5, dash=(8, 3, 2, 3)))
    out.append(
        up.Series(label="now", stroke=MARKER, width=0, points={"show": True, "size": 9, "fill": MARKER})
    )
    return tuple(out)


def track_figure(
    current: Run, baseline: Run | None, linear: Run | None, marker_time: float | None
) -> go.Figure:
    """North (up) against east (right), equal axes, with the ship's position now."""
    fig = go.Figure()
    k = stride(current.time_s.size)
    for run, name, color, dash in (
        (baseline, "baseline", BASELINE, "dash"),
        (linear, "linear", LINEAR, "dashdot"),
        (current, "track", COLORS[0], "solid"),
    ):
        if run is None or "north_m" not in run.series:
            continue
        fig.add_trace(
            go.Scatter(
                x=run.series["east_m"][::k],
                y=run.series["north_m"][::k],
                mode="lines",
                name=name,
                line={"color": color, "dash": dash, "width": 2},
            )
        )
    if marker_time is not None and "north_m" in current.series and current.time_s.size:
        i = int(np.clip(np.searchsorted(current.time_s, marker_time), 0, current.time_s.size - 1))
        fig.add_trace(
            go.Scatter(
                x=[current.series["east_m"][i]],
                y=[current.series["north_m"][i]],
                mode="markers",
                name="now",
                marker={"color": MARKER, "size": 10},
            )
        )
    fig.update_layout(
        title="Track (plan view)",
        xaxis_title="east (m)",
        yaxis_title="north (m)",
        height=360,
        margin={"l": 50, "r": 10, "t": 40, "b": 40},
        legend={"orientation": "h", "y": -0.2},
        yaxis={"scaleanchor": "x", "scaleratio": 1},
    )
    return fig
