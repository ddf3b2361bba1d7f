"""The model of a record: the vessel driven by the record's measured rudder (no steering machine), from the
record's initial state, on the record's own time grid; many parameter variants in one batched run.

The rudder of every variant is the record's ``rudder_deg``, linear between samples and evaluated at the
RK4 stage times (a :class:`~backend.ships.commands.TimeSeries` command with the servo gain set to
:data:`~backend.ships.integrate.MEASURED_RUDDER`, so the command is the rudder angle itself). Each
variant is a row of :func:`backend.ships.integrate.run_batch`: the perturbed models of a Jacobian are one
call per record (and per chunk of :data:`~backend.ships.work.CHUNK_STEPS` steps, between which the budget
is looked at).

The initial state is the vessel's straight running at the record's speed (the first ``speed_m_s`` or
``surge_m_s`` sample, else ``initial_speed_m_s``, else the nominal speed), with every measured state
replaced by the record's value at its start: a straight line fitted to the samples before the rudder
first moves (at most :data:`START_WINDOW_S`), so one noisy sample does not offset a whole run.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from backend.ships import commands, integrate, simulate, work
from backend.ships.build import Variant, build, run_constants
from backend.ships.errors import InputError
from backend.ships.identification.records import CHANNELS, DEG, IdentificationError, Record
from backend.ships.vessels.base import Vessel, check_speed

START_WINDOW_S = 2.0  # s: the initial state is fitted over at most this much of the record's start
RUDDER_STILL_DEG = 0.05  # the rudder "moves" once it is this far from its first value


@dataclass(frozen=True)
class Setup:
    """One record ready to run: its command, grid, initial measured states and the channels fitted."""

    record: Record
    command: commands.TimeSeries
    dt: float  # s, the kernels' output interval
    n_out: int
    n_sub: int
    speed: float  # m/s, the approach speed the model is built at
    start: Mapping[str, float]  # physics state name -> initial value (SI, rad) from the record
    fitted: tuple[str, ...]  # record columns fitted (present and a state of the vessel)
    on_grid: bool  # the record's times are the kernels' grid (uniform sampling)

    @property
    def steps(self) -> int:
        return (self.n_out - 1) * self.n_sub


def _start_value(t: np.ndarray, y: np.ndarray, n: int) -> tuple[float, float]:
    """(value, slope) at t = 0 of a straight line through the first ``n`` samples."""
    if n < 3:
        slope = (y[1] - y[0]) / (t[1] - t[0]) if t.size > 1 else 0.0
        return float(y[0]), float(slope)
    slope, intercept = np.polyfit(t[:n], y[:n], 1)
    return float(intercept), float(slope)


def setup(
    vessel: Vessel, record: Record, speed: float | None, field: str, limits: work.Limits = work.LIMITS
) -> Setup:
    """Check a record against the vessel and the work limits and make its :class:`Setup`."""
    t = record.time
    on_grid = record.uniform
    dt = record.duration / (record.samples - 1) if on_grid else float(np.median(np.diff(t)))
    if not on_grid:
        dt = min(dt, simulate.MAX_STEP)
    if dt < limits.min_sample_time_s - 1e-12:
        raise IdentificationError(
            f"the record is sampled every {dt:g} s; at least {limits.min_sample_time_s:g} s",
            f"{field}.time_s",
        )
    n_out = math.floor(record.duration / dt + 1e-6) + 1 if not on_grid else record.samples
    n_sub = max(1, math.ceil(dt / simulate.MAX_STEP - 1e-9))
    if record.duration > limits.max_duration_s or n_out > limits.max_samples_per_run:
        raise IdentificationError(
            f"the record is {record.duration:g} s with {n_out} samples; the published limits are "
            f"{limits.max_duration_s:g} s and {limits.max_samples_per_run} samples per run",
            f"{field}.time_s",
        )
    if (n_out - 1) * n_sub > limits.max_steps_per_run:
        raise IdentificationError(
            f"the record needs {(n_out - 1) * n_sub} RK4 steps; at most {limits.max_steps_per_run} per run",
            f"{field}.time_s",
        )
    moved = np.flatnonzero(np.abs(record.rudder - record.rudder[0]) > RUDDER_STILL_DEG * DEG)
    still = int(moved[0]) if moved.size else record.samples
    window = max(1, min(still, int(np.searchsorted(t, START_WINDOW_S, side="right"))))
    ch = vessel.channels
    start: dict[str, float] = {}
    present = record.channels
    for name, (state, factor) in CHANNELS.items():
        if name in present and state in ch:
            start[state] = _start_value(t, present[name], window)[0] / factor
    if "r" not in start and "psi" in start and "heading_deg" in present:
        start["r"] = _start_value(t, present["heading_deg"], window)[1] * DEG
    if "u" not in start and "speed_m_s" in present and "u" in ch:
        start["u"] = start.pop("speed", float(present["speed_m_s"][0]))
    start.pop("speed", None)
    if "u" in start:
        column = "surge_m_s" if "surge_m_s" in present else "speed_m_s"
        approach, speed_field = start["u"], f"{field}.{column}"
    else:
        approach = speed if speed is not None else vessel.nominal_speed
        speed_field = "initial_speed_m_s"
    try:
        check_speed(vessel, vessel.table.published, approach, speed_field)
    except InputError as err:
        raise IdentificationError(str(err), speed_field) from None
    fitted = tuple(n for n in present if CHANNELS[n][0] in ch or (n == "speed_m_s" and "u" in ch))
    if not fitted:
        raise IdentificationError(
            f"none of the record's channels ({', '.join(present)}) is a state of {vessel.id}",
            f"{field}.heading_deg",
        )
    command = commands.TimeSeries(tuple(float(x) for x in t), tuple(float(x) for x in record.rudder))
    return Setup(record, command, dt, n_out, n_sub, float(approach), start, fitted, on_grid)


def _threads(rows: int) -> int:
    return max(1, min(os.cpu_count() or 1, rows))


def run_variants(
    vessel: Vessel,
    s: Setup,
    variants: Sequence[Variant],
    budget: work.Budget | None = None,
    offsets: Sequence[np.ndarray] | None = None,
    bias: float = 0.0,
) -> tuple[list[np.ndarray], np.ndarray]:
    """Every variant under the record's rudder in one batched run: for each, the kernels' output (the
    integrated state, then the rudder, per sample of the grid; a run that stopped early holds its last
    valid sample), and each run's integrator status (``integrate.OK``...). ``offsets``: per variant, a
    change of the initial measured states (SI, rad; in the order of :attr:`Setup.start`). ``bias`` (rad):
    the rudder's neutral angle, subtracted from the record's rudder (the model is driven by
    ``rudder - bias``)."""
    builds = [build(vessel, v, s.speed) for v in variants]
    nx = len(vessel.state_names)
    PB = np.stack([b.P for b, _, _ in builds])
    PB[:, 2] = integrate.MEASURED_RUDDER
    Z0 = np.zeros((len(builds), nx + 1))
    for i, (b, _, _) in enumerate(builds):
        Z0[i, :nx] = b.x0
        for state, value in s.start.items():
            Z0[i, vessel.channels[state]] = value
        Z0[i, nx] = s.record.rudder[0] - bias
        if offsets is not None:
            for state, d in zip(s.start, offsets[i], strict=True):
                Z0[i, vessel.channels[state]] += d
    lims = [run_constants(vessel, s.speed, None, values, b.P) for b, values, _ in builds]
    kind, cpar, ts_t, ts_a = commands.encode(s.command)
    if bias != 0.0:
        ts_a = ts_a - bias
    OUT = np.empty((len(builds), s.n_out, nx + 2))
    CSTATE = np.zeros((len(builds), integrate.CSTATE_SIZE))
    info = np.zeros((len(builds), 3))
    kern = integrate.kernels(vessel.rhs)
    groups = [g for g in np.array_split(np.arange(len(builds)), _threads(len(builds))) if g.size]
    per = max(1, work.CHUNK_STEPS // (s.n_sub * max(1, len(builds) // len(groups))))
    bounds = [0, *range(1 + per, s.n_out, per), s.n_out]
    structure = builds[0][0].S

    def task(idx: np.ndarray) -> None:
        rows = slice(int(idx[0]), int(idx[-1]) + 1)
        for j0, j1 in itertools.pairwise(bounds):
            work.check(budget)
            kern.run_batch(
                Z0[rows],
                PB[rows],
                structure,
                kind,
                cpar,
                ts_t,
                ts_a,
                s.dt,
                s.n_sub,
                j0,
                j1,
                lims[int(idx[0])],
                OUT[rows],
                CSTATE[rows],
                info[rows],
            )

    if len(groups) == 1:
        task(groups[0])
    else:
        list(simulate._POOL.map(task, groups))
    outputs = []
    for i in range(len(builds)):
        n_valid = max(1, int(info[i, 0]))
        out = OUT[i]
        if n_valid < s.n_out:
            out[n_valid:] = out[n_valid - 1]
        outputs.append(out)
    return outputs, info[:, 1].astype(int)


def series(vessel: Vessel, s: Setup, out: np.ndarray) -> dict[str, np.ndarray]:
    """The physics series (SI, rad: ``u v speed p r phi psi north east`` as the vessel has them, and
    ``delta`` the rudder it was driven by) of one run, at the record's times."""
    ch = vessel.channels
    grid = np.arange(s.n_out) * s.dt
    raw = {name: out[:, i] for name, i in ch.items()}
    if "u" in raw:
        raw["speed"] = np.hypot(raw["u"], raw.get("v", 0.0))
    raw["delta"] = out[:, len(vessel.state_names) + 1]
    if s.on_grid:
        return raw
    return {name: np.interp(s.record.time, grid, y) for name, y in raw.items()}


def channels(vessel: Vessel, s: Setup, out: np.ndarray) -> dict[str, np.ndarray]:
    """The fitted channels of one run in the record's column units, at the record's times."""
    phys = series(vessel, s, out)
    return {name: phys[CHANNELS[name][0]] * CHANNELS[name][1] for name in s.fitted}
