"""Sensitivity panel (P&B section 8.2): run the study as a job with a progress bar and a cancel button;
a bar chart of J_roll and J_steering per parameter; clickable bars that load one parameter change, under the
study's test, as the current what-if run.

viser 1.1.1's Plotly handle sends no click events to Python, so the chart is drawn twice: a Plotly figure to
read, and beside it, for the most influential parameters, one row of buttons per parameter (one per change,
labelled with its J) to click. The text and figure functions are pure (tested without a browser).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import plotly.graph_objects as go
import viser

from frontend.panels.plots import COLORS
from frontend.state import ParameterEdit, Settings
from shared_models.sensitivity import (
    SensitivityRequest,
    SensitivityResponse,
    SensitivityRow,
    SensitivitySummaryRow,
)

TESTS = {"step": "10° port step (test 1)", "chirp": "5° chirp, period 10 → 6 s (test 2)"}
LABEL_TESTS = {v: k for k, v in TESTS.items()}
BAR_ROWS = 8  # parameters with clickable bars
CHART_ROWS = 15  # parameters in the chart


class ChangesError(ValueError):
    pass


def parse_changes(text: str) -> list[float]:
    """'-50, -10, 10, 50' -> [-50.0, -10.0, 10.0, 50.0]; a clear error naming the bad entry."""
    out = []
    for i, part in enumerate(p for p in text.replace(";", ",").split(",") if p.strip()):
        try:
            out.append(float(part.strip().replace("−", "-").rstrip("%")))
        except ValueError:
            raise ChangesError(f"change {i + 1} ({part.strip()!r}) is not a number") from None
    if not out:
        raise ChangesError("give at least one change in percent, e.g. -50, -10, 10, 50")
    return out


def request_for(settings: Settings, changes: list[float]) -> SensitivityRequest:
    """The study for the Run tab's vessel and speed, both tests, as a job (so progress can be shown)."""
    return SensitivityRequest(
        vessel=settings.vessel,
        changes_percent=changes,
        tests=["step", "chirp"],
        speed_m_s=settings.speed_m_s,
        mode="job",
    )


def ranked(resp: SensitivityResponse, test: str) -> list[SensitivitySummaryRow]:
    return sorted((r for r in resp.summary if r.test == test), key=lambda r: r.rank)


def row_for(resp: SensitivityResponse, test: str, parameter: str, change: float) -> SensitivityRow | None:
    return next(
        (
            r
            for r in resp.rows
            if r.test == test and r.parameter == parameter and abs(r.change_percent - change) < 1e-9
        ),
        None,
    )


def _largest_column(row: SensitivitySummaryRow) -> tuple[float | None, float | None]:
    """(J_roll, J_steering) of the largest |change| (the first column), the larger sign of each."""
    if not row.columns:
        return None, None
    c = row.columns[0]
    return c.J_roll_percent, c.J_steering_percent


def figure(resp: SensitivityResponse, test: str) -> go.Figure:
    """Horizontal bars of J_roll and J_steering at the largest |change|, most influential at the top."""
    rows = ranked(resp, test)[:CHART_ROWS]
    names = [r.parameter for r in rows][::-1]
    roll = [_largest_column(r)[0] for r in rows][::-1]
    steer = [_largest_column(r)[1] for r in rows][::-1]
    m = rows[0].columns[0].change_percent if rows and rows[0].columns else 0.0
    fig = go.Figure()
    fig.add_trace(go.Bar(y=names, x=roll, orientation="h", name="J_roll (%)", marker={"color": COLORS[0]}))
    fig.add_trace(
        go.Bar(y=names, x=steer, orientation="h", name="J_steering (%)", marker={"color": "#2ca02c"})
    )
    fig.update_layout(
        title=f"{TESTS.get(test, test)}: ±{m:g} %, the larger sign",
        barmode="group",
        height=120 + 26 * max(len(rows), 1),
        margin={"l": 90, "r": 10, "t": 40, "b": 40},
        xaxis_title="J (%)",
        legend={"orientation": "h", "y": -0.12},
    )
    return fig


def bar_label(row: SensitivityRow | None) -> str:
    if row is None:
        return "–"
    sign = f"{row.change_percent:+g}%"
    if row.J_roll_percent is None or row.J_steering_percent is None:
        return f"{sign}: diverged"
    return f"{sign}: {row.J_roll_percent:.1f} / {row.J_steering_percent:.1f}"


def table_markdown(resp: SensitivityResponse, test: str, n: int = 12) -> str:
    """The Tables 1-2 layout: per |change| the larger sign of J_roll and J_steering, then both signs."""
    rows = ranked(resp, test)[:n]
    if not rows:
        return "_No rows._"
    mags = [c.change_percent for c in rows[0].columns]
    head = "| # | parameter | " + " | ".join(f"J_roll ±{m:g} | J_steer ±{m:g}" for m in mags) + " |"
    sep = "| --- | --- | " + " | ".join("--- | ---" for _ in mags) + " |"

    def f(x: float | None) -> str:
        return "div." if x is None else f"{x:.2f}"

    lines = [
        f"**{resp.vessel}** at {resp.speed_m_s:.2f} m/s, {resp.runs} runs of {resp.duration_s:g} s "
        f"in {resp.compute_ms:.0f} ms — {TESTS.get(test, test)}",
        "",
        head,
        sep,
    ]
    for r in rows:
        cells = " | ".join(f"{f(c.J_roll_percent)} | {f(c.J_steering_percent)}" for c in r.columns)
        lines.append(f"| {r.rank} | {md(r.parameter)} | {cells} |")
    lines += ["", "Click a bar below to load that change as the what-if run (Run tab)."]
    return "\n".join(lines)


def md(text: str) -> str:
    """``text`` inside a Markdown table cell: its pipes (N_|u|r) escaped."""
    return text.replace("|", "\\|")


def bar_layout(resp: SensitivityResponse, test: str, rows: int = BAR_ROWS) -> list[tuple[str, list[float]]]:
    """(parameter, changes) of each clickable bar row: the ``rows`` most influential parameters."""
    return [(r.parameter, list(resp.changes_percent)) for r in ranked(resp, test)[:rows]]


def what_if(settings: Settings, test: str, parameter: str, change: float) -> Settings:
    """The Run tab's settings for one bar: the study's test command, the parameter changed alone."""
    base = replace(
        settings, duration_s=150.0, start_s=0.0, edits=((parameter, ParameterEdit(percent=change)),)
    )
    if test == "chirp":
        return replace(base, kind="chirp", angle_deg=5.0, period_start_s=10.0, period_end_s=6.0)
    return replace(base, kind="step", angle_deg=10.0)


@dataclass
class SensitivityPanel:
    changes: viser.GuiTextHandle
    test: viser.GuiDropdownHandle[str]
    run: viser.GuiButtonHandle
    cancel: viser.GuiButtonHandle
    progress: viser.GuiProgressBarHandle
    text: viser.GuiMarkdownHandle
    plot: viser.GuiPlotlyHandle
    bars: list[viser.GuiButtonGroupHandle]

    def selected_test(self) -> str:
        return LABEL_TESTS[self.test.value]

    def busy(self, on: bool) -> None:
        self.run.disabled = on
        self.cancel.disabled = not on
        self.progress.visible = on
        if on:
            self.progress.value = 0.0

    def show(self, resp: SensitivityResponse, test: str) -> list[tuple[str, list[float]]]:
        """Table, chart and clickable bars for ``test``; returns what each bar row holds."""
        self.text.content = table_markdown(resp, test)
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


def build(gui: viser.GuiApi) -> SensitivityPanel:
    gui.add_markdown(
        "Each hydrodynamic coefficient changed alone (P&B 8.2), at the Run tab's vessel and speed. "
        "J (eqs. 57-58): the change of the roll (p, φ) and sway-yaw (v, r) energy, in percent."
    )
    changes = gui.add_text("Changes (%)", initial_value="-50, -10, 10, 50")
    test = gui.add_dropdown("Show test", options=tuple(TESTS.values()), initial_value=TESTS["step"])
    run = gui.add_button("Run study", icon=viser.Icon.CHART_BAR)
    cancel = gui.add_button("Cancel", icon=viser.Icon.PLAYER_STOP, disabled=True)
    progress = gui.add_progress_bar(0.0, animated=True, visible=False)
    text = gui.add_markdown("_No study yet._")
    plot = gui.add_plotly(go.Figure(), aspect=0.9)
    bars = [gui.add_button_group(f"{i + 1}.", options=("–",), visible=False) for i in range(BAR_ROWS)]
    return SensitivityPanel(changes, test, run, cancel, progress, text, plot, bars)
