"""The Identify tab's figures and texts: each record with the identified model overlaid on every measured
channel, the estimates with their intervals, the correlation as a heat map, the warnings, the validation
records' errors and manoeuvre metrics. No viser: the panel (:mod:`frontend.panels.identify`) shows them."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from frontend.figures import TOOLBAR_PX
from frontend.figures.sensitivity import md
from shared_models.identification import (
    IdentificationRequest,
    IdentificationResponse,
    ManoeuvreMetrics,
    RecordSpec,
)

# every channel the fit can use, in the order drawn: (symbol and unit on the axis, the name in the title)
CHANNELS: dict[str, tuple[str, str]] = {
    "heading_deg": ("ψ (deg)", "heading"),
    "yaw_rate_deg_s": ("r (deg/s)", "yaw rate"),
    "heel_deg": ("φ (deg)", "heel"),
    "roll_rate_deg_s": ("p (deg/s)", "roll rate"),
    "speed_m_s": ("U (m/s)", "speed"),
    "surge_m_s": ("u (m/s)", "surge"),
    "sway_m_s": ("v (m/s)", "sway"),
    "north_m": ("x (m)", "north"),
    "east_m": ("y (m)", "east"),
    "shaft_speed_rpm": ("n (rpm)", "shaft speed"),
    "n_P": ("n_P (rev/s)", "shaft speed"),
}
KINDS = {"zigzag": "a zig-zag", "turning_circle": "a turning circle"}  # what a held-out record is
RECORD_COLOR = "#222222"
MODEL_COLOR = "#d62728"
RUDDER_COLOR = "#7f7f7f"
ROW_PX = 120.0  # the height of one channel's plot
WIDTH_PX = 330.0  # the control panel's plot width (as frontend.figures.sensitivity)


def measured(record: RecordSpec) -> dict[str, np.ndarray]:
    """The record's columns as numbers (CSV text or arrays; an empty or unreadable cell is NaN). A heading
    is unwrapped as the fit unwraps it (a compass's 0..360 is continuous)."""
    out: dict[str, np.ndarray] = {}
    if record.csv is not None:
        rows = list(csv.reader(io.StringIO(record.csv)))
        if rows:
            names = [n.strip() for n in rows[0]]
            values = [[_number(c) for c in row] for row in rows[1:] if any(c.strip() for c in row)]
            for j, n in enumerate(names):
                out[n] = np.array([v[j] if j < len(v) else math.nan for v in values])
    else:
        for n in RecordSpec.columns():
            col = getattr(record, n)
            if col is not None:
                out[n] = np.asarray(col, dtype=float)
    if "heading_deg" in out:
        h = out["heading_deg"]
        ok = np.isfinite(h)
        h = h.copy()
        h[ok] = np.degrees(np.unwrap(np.radians(h[ok])))
        out["heading_deg"] = h
    return out


def _number(cell: str) -> float:
    try:
        return float(cell)
    except ValueError:
        return math.nan


def overlay(
    title: str, record: RecordSpec, time_s: list[float], model: dict[str, list[float]], rms: dict[str, float]
) -> go.Figure:
    """The rudder that drove the model, then every fitted channel: the record and the model overlaid, the
    RMS of their difference in each plot's title."""
    data = measured(record)
    channels = [c for c in CHANNELS if c in model]
    rows = 1 + len(channels)
    titles = ["rudder δ (measured: drives the model)"] + [
        f"{CHANNELS[c][1]}: RMS {rms.get(c, math.nan):.3g} {CHANNELS[c][0].split('(')[-1].rstrip(')')}"
        for c in channels
    ]
    fig = make_subplots(
        rows=rows, cols=1, shared_xaxes=True, vertical_spacing=0.35 / rows, subplot_titles=titles
    )
    t = np.asarray(time_s, dtype=float)
    rec_t = data.get("time_s", t)
    if "rudder_deg" in data:
        fig.add_trace(
            go.Scatter(
                x=rec_t, y=data["rudder_deg"], name="rudder", line={"color": RUDDER_COLOR}, showlegend=False
            ),
            row=1,
            col=1,
        )
    fig.update_yaxes(title_text="δ (deg)", row=1, col=1)
    for i, c in enumerate(channels, start=2):
        if c in data:
            fig.add_trace(
                go.Scatter(
                    x=rec_t,
                    y=data[c],
                    name="record",
                    legendgroup="record",
                    showlegend=i == 2,
                    line={"color": RECORD_COLOR, "width": 3},
                ),
                row=i,
                col=1,
            )
        fig.add_trace(
            go.Scatter(
                x=t,
                y=model[c],
                name="identified model",
                legendgroup="model",
                showlegend=i == 2,
                line={"color": MODEL_COLOR, "width": 1.5, "dash": "dash"},
            ),
            row=i,
            col=1,
        )
        fig.update_yaxes(title_text=CHANNELS[c][0], row=i, col=1)
    fig.update_xaxes(title_text="t (s)", row=rows, col=1)
    fig.update_annotations(font_size=11)
    fig.update_layout(
        title={"text": title, "y": 1.0, "yref": "container", "yanchor": "top", "pad": {"t": TOOLBAR_PX}},
        height=aspect_of(rows) * WIDTH_PX,
        margin={"l": 60, "r": 10, "t": TOOLBAR_PX + 50, "b": 75},
        # under the time axis: at the top it ran into Plotly's toolbar
        legend={"orientation": "h", "x": 0.0, "y": 0.0, "yref": "container", "yanchor": "bottom"},
    )
    return fig


def aspect_of(rows: int) -> float:
    """Height / width of an overlay of ``rows`` plots (the panel is narrow: each plot keeps its height)."""
    return (ROW_PX * rows + 165.0) / WIDTH_PX


def heat_map(resp: IdentificationResponse) -> go.Figure:
    """The estimates' correlation matrix, -1 blue .. +1 red, each cell labelled with its value."""
    names = resp.correlation.parameters
    z = np.asarray(resp.correlation.matrix, dtype=float)
    fig = go.Figure(
        go.Heatmap(
            z=z,
            x=names,
            y=names,
            zmin=-1.0,
            zmax=1.0,
            colorscale="RdBu",
            reversescale=True,
            text=[[f"{v:+.2f}" for v in row] for row in z],
            texttemplate="%{text}",
            colorbar={"title": {"text": "ρ"}, "thickness": 12},
            hovertemplate="ρ(%{y}, %{x}) = %{z:.3f}<extra></extra>",
        )
    )
    fig.update_layout(
        title={
            "text": "Correlation of the estimates",
            "y": 1.0,
            "yref": "container",
            "yanchor": "top",
            "pad": {"t": TOOLBAR_PX},
        },
        margin={"l": 80, "r": 10, "t": TOOLBAR_PX + 40, "b": 70},
        yaxis={"autorange": "reversed"},
    )
    return fig


def summary_markdown(resp: IdentificationResponse) -> str:
    """The fit's outcome: status, work, residual variance; the parameters the sensitivity study chose when
    they were suggested (why: :func:`selection_markdown`)."""
    mark = "" if resp.status == "converged" else "⚠ "  # no emoji: headless Chromium draws a box for ✅
    text = (
        f"{mark}**{resp.status}** ({resp.message}) — base **{resp.vessel}**, {resp.iterations} evaluations, "
        f"{resp.runs} model runs, {resp.compute_ms / 1000:.1f} s; residual variance "
        f"{resp.residual_variance:.3g} (about 1: the model fits down to the noise)"
    )
    if resp.selection is not None:
        chosen = ", ".join(f"`{p}`" for p in resp.selection.parameters)
        text += f"\n\n**Suggested by sensitivity:** {chosen} (why: the folder below the warnings)"
    biases = [
        f"{md(r.label)} {r.rudder_bias_deg:+.3f}° ± {r.rudder_bias_std_error_deg or 0.0:.3f}°"
        for r in resp.fit.records
        if r.rudder_bias_deg is not None
    ]
    if biases:
        text += "\n\n**Rudder bias** (the model was driven by the rudder less it): " + "; ".join(biases)
    return text


def selection_markdown(resp: IdentificationResponse) -> str:
    """Why these parameters: each candidate's J values on these records and the verdict."""
    if resp.selection is None:
        return ""
    lines = [
        "| parameter | J_steer (%) | J_roll (%) | verdict |",
        "| --- | --- | --- | --- |",
    ]
    for r in resp.selection.ranking[:12]:
        lines.append(f"| {md(r.parameter)} | {_pct(r.J_steering)} | {_pct(r.J_roll)} | {md(r.verdict)} |")
    return "\n".join(lines)


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{x:.2f}"


def estimates_markdown(resp: IdentificationResponse) -> str:
    """Each estimate as a factor on its published value with its 95 % interval and whether it ended at a
    bound of its admissible range; then the values themselves. Two narrow tables: one of six columns ran
    over the control panel's width in wrapped lines."""
    lines = [
        "| parameter | scale | 95 % interval | at bound |",
        "| --- | --- | --- | --- |",
    ]
    for name, e in resp.estimates.items():
        lo, hi = e.ci95_scale
        digits = _digits(hi - lo)
        bound = "⚠ **yes**" if e.at_bound else "no"
        lines.append(f"| {md(name)} | **{e.scale:.4f}** | {lo:.{digits}f} … {hi:.{digits}f} | {bound} |")
    lines += ["", "| parameter | estimate | published | unit |", "| --- | --- | --- | --- |"]
    for name, e in resp.estimates.items():
        lines.append(f"| {md(name)} | {e.value:.5g} | {e.published:.5g} | {md(e.unit)} |")
    lines.append("")
    lines.append("_scale = estimate / published; the interval counts the noise, not model error._")
    return "\n".join(lines)


def _digits(width: float) -> int:
    """Decimals that tell an interval's ends apart (4 to 8)."""
    if not math.isfinite(width) or width <= 0.0:
        return 4
    return int(min(8, max(4, 1 - math.floor(math.log10(width)))))


def warnings_markdown(resp: IdentificationResponse) -> str:
    if not resp.warnings:
        return "**Warnings:** none."
    return "**Warnings:**\n\n" + "\n".join(f"- ⚠ {w}" for w in resp.warnings)


def _metrics(m: ManoeuvreMetrics | None) -> str:
    if m is None:
        return "–"
    parts = []
    if m.overshoots_deg:
        parts.append("overshoots " + " / ".join(f"{x:.2f}°" for x in m.overshoots_deg))
    if m.advance_m is not None:
        parts.append(f"advance {m.advance_m:.1f} m")
    if m.tactical_diameter_m is not None:
        parts.append(f"tactical diameter {m.tactical_diameter_m:.1f} m")
    return ", ".join(parts) or "–"


def validation_markdown(resp: IdentificationResponse) -> str:
    """The held-out records: each channel's RMS error of the identified and of the base ship, and the
    manoeuvre's metrics of the record, the identified ship and the base."""
    if not resp.validation.records:
        return "_No validation record: upload one to see how the identified ship predicts a held-out run._"
    out = []
    for v in resp.validation.records:
        out += [
            f"**Validation: {md(v.label) or 'record'}**" + (f" ({KINDS[v.kind]})" if v.kind else ""),
            "",
            "| channel | RMS identified | RMS base |",
            "| --- | --- | --- |",
        ]
        for c, x in v.rms.items():
            name, symbol = CHANNELS.get(c, (c, c))[1], CHANNELS.get(c, ("", ""))[0]
            out.append(f"| {name} {symbol} | {x:.3g} | {v.base_rms.get(c, math.nan):.3g} |")
        if v.kind is not None:
            out += ["", "| | metrics |", "| --- | --- |"]
            for who in ("record", "identified", "base"):
                out.append(f"| {who} | {_metrics(v.metrics.get(who))} |")
        out.append("")
    return "\n".join(out)


def records_of(
    req: IdentificationRequest, resp: IdentificationResponse
) -> list[tuple[str, go.Figure, float]]:
    """(title, overlay, its aspect) of every fitted record, then of every validation record (the model:
    the identified ship's prediction)."""
    out = []
    pairs = [
        ("Fitted", s, f.label, f.time_s, f.model, f.rms)
        for s, f in zip(req.records, resp.fit.records, strict=True)
    ]
    pairs += [
        ("Validation", s, v.label, v.time_s, v.model, v.rms)
        for s, v in zip(req.validation, resp.validation.records, strict=True)
    ]
    for kind, spec, label, time_s, model, rms in pairs:
        title = f"{kind}: {_short(label or 'record')}"
        rows = 1 + len([c for c in CHANNELS if c in model])
        out.append((title, overlay(title, spec, time_s, model, rms), aspect_of(rows)))
    return out


def _short(label: str, n: int = 48) -> str:
    """A title that fits the narrow panel's width (the full label is in the record's own list)."""
    return label if len(label) <= n else label[: n - 1] + "…"
