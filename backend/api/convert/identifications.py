"""POST /identifications: request -> checked plan (``backend/ships/identification``) -> the fit -> the
answer, with the identified ship stored (``backend/services/identification_job.py``)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from backend.api import errors
from backend.api.convert.common import vessel_for
from backend.services import identification_job as job
from backend.services import render
from backend.services.engines import Engine
from backend.services.storage import StoreHandle
from backend.settings import VesselSettings
from backend.ships import work
from backend.ships.identification import estimate, identify, metrics, records
from backend.ships.identification.estimate import Plan, Problem
from backend.ships.vessels.base import Vessel
from shared_models.identification import IdentificationRequest, RecordSpec

SYNC_MAX_STEPS = 1_500_000  # RK4 steps of a usual identification answered at once (a few seconds)


def _record(spec: RecordSpec, vessel: Vessel, where: str) -> records.Record:
    if spec.csv is not None:
        columns: dict[str, Any] = records.parse_csv(spec.csv, f"{where}.csv")
        csv_field: str | None = f"{where}.csv"
    else:
        columns = {n: getattr(spec, n) for n in RecordSpec.columns() if getattr(spec, n) is not None}
        csv_field = None
    label = spec.label or where
    limit = vessel.table.published.get("delta_max")
    return records.check_record(columns, label, where, spec.noise, limit, csv_field)


def plan(req: IdentificationRequest, limits: work.Limits = work.LIMITS) -> Plan:
    """The checked plan; 404 for an unknown vessel, 422 naming the field otherwise."""
    vessel = vessel_for(req.vessel)
    with errors.physics():
        fitted = [_record(r, vessel, f"records.{i}") for i, r in enumerate(req.records)]
        held = [_record(r, vessel, f"validation.{i}") for i, r in enumerate(req.validation)]
        return identify.plan(
            vessel,
            fitted,
            held,
            req.parameters,
            req.initial_speed_m_s,
            req.starts,
            req.seed,
            limits,
            req.rudder_bias,
            req.bounds,
        )


def typical_steps(p: Plan) -> int:
    return p.typical_runs * max(s.steps for s in (*p.records, *p.validation))


def small(p: Plan) -> bool:
    return typical_steps(p) <= SYNC_MAX_STEPS


def _degrees(x: float | None) -> float | None:
    return None if x is None else _finite(math.degrees(x))


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _metrics(m: metrics.Metrics | None) -> dict[str, Any] | None:
    if m is None:
        return None
    return {
        "kind": m.kind,
        "overshoots_deg": list(m.overshoots_deg),
        "advance_m": m.advance_m,
        "tactical_diameter_m": m.tactical_diameter_m,
    }


def provenance(result: identify.Result) -> list[str]:
    """What the stored ship's notes say of where it came from."""
    fits = "; ".join(
        f"{f.label}: " + ", ".join(f"{c} RMS {v:.4g}" for c, v in f.errors.rms.items()) for f in result.fit
    )
    estimates = ", ".join(
        f"{e.name} = {e.value:.6g} (x{e.scale:.4f}, 95 % [{e.ci95[0]:.6g}, {e.ci95[1]:.6g}])"
        for e in result.estimates
    )
    biases = [
        f"{f.label} {math.degrees(f.rudder_bias):+.3f}°" for f in result.fit if f.rudder_bias is not None
    ]
    bias = [f"Rudder biases estimated: {', '.join(biases)}."] if biases else []
    return [
        f"Identified from trial records, SHA-256 {result.records_sha256} (records: "
        + ", ".join(f.label for f in result.fit)
        + ").",
        f"Method: {identify.METHOD}; status {result.status}.",
        f"Estimates: {estimates}.",
        f"Residuals: {fits}.",
        *bias,
    ]


def body(
    p: Plan,
    result: identify.Result,
    saved: job.Saved,
    compute_ms: float,
    token: str | None,
    engine: str = "local",
    workers: int | None = None,
) -> bytes:
    """The answer's JSON (the series written from numpy); ``token`` the stored ship's delete token, given
    when the ship is new (answered at once)."""
    table = p.vessel.table
    estimates = {
        e.name: {
            "value": e.value,
            "published": e.published,
            "scale": e.scale,
            "std_error": e.std_error,
            "ci95": list(e.ci95),
            "ci95_scale": list(e.ci95_scale),
            "unit": table[e.name].unit,
            "at_bound": e.at_bound,
        }
        for e in result.estimates
    }
    corr = np.nan_to_num(result.correlation, nan=0.0)
    warnings = list(result.warnings) + ([saved.warning] if saved.warning else [])
    fit_records = [
        {
            "label": f.label,
            "rms": f.errors.rms,
            "max": f.errors.max,
            "sha256": s.record.sha256,
            "noise": f.noise,
            "time_s": f.time,
            "model": dict(f.model),
            "rudder_bias_deg": _degrees(f.rudder_bias),
            "rudder_bias_std_error_deg": _degrees(f.rudder_bias_std_error),
        }
        for f, s in zip(result.fit, p.records, strict=True)
    ]
    validation = [
        {
            "label": v.label,
            "rms": v.identified.rms,
            "max": v.identified.max,
            "base_rms": v.base.rms,
            "base_max": v.base.max,
            "kind": v.kind,
            "metrics": {
                "record": _metrics(v.record_metrics),
                "identified": _metrics(v.identified_metrics),
                "base": _metrics(v.base_metrics),
            },
            "time_s": v.time,
            "model": dict(v.model),
            "rudder_bias_deg": math.degrees(v.rudder_bias),
        }
        for v in result.validation
    ]
    selection = None
    if result.choice is not None:
        selection = {
            "parameters": list(result.choice.parameters),
            "measure": result.choice.measure,
            "ranking": [
                {"parameter": n, "J_steering": js, "J_roll": jr, "verdict": verdict}
                for n, js, jr, verdict in result.choice.ranking
            ],
        }
    answer = {
        "vessel": result.vessel,
        "estimates": estimates,
        "correlation": {"parameters": list(result.parameters), "matrix": list(corr)},  # rows
        "warnings": warnings,
        "fit": {"records": fit_records},
        "validation": {"records": validation},
        "selection": selection,
        "vessel_id": saved.vessel_id,
        "vessel_delete_token": token if saved.new else None,
        "status": result.status,
        "message": result.message,
        "iterations": result.iterations,
        "jacobians": result.jacobians,
        "runs": result.runs,
        "residual_variance": _finite(result.s2),
        "degrees_of_freedom": result.dof,
        "records_sha256": result.records_sha256,
        "method": identify.METHOD,
        "compute_ms": compute_ms,
        "engine": engine,
        "workers": workers,
    }
    return render.json_body(answer)


Saver = Callable[[str, dict[str, float], str, list[str], str | None], job.Saved]


def saver(handle: StoreHandle, limits: VesselSettings) -> Saver:
    def save(
        base: str, values: dict[str, float], name: str, notes: list[str], owner: str | None
    ) -> job.Saved:
        return job.save(handle, limits, base, values, name, notes, owner)

    return save


@dataclass(frozen=True)
class Fitted:
    """An identification fitted (in a compute slot), its ship not yet stored (outside it: the store's
    writes wait for the database)."""

    request: IdentificationRequest
    plan: Plan
    result: identify.Result
    compute_ms: float
    engine: str = "local"  # where several starts were fitted
    workers: int | None = None  # the cluster's workers then


def starts_on(
    engine: Engine, budget: work.Budget, progress: Callable[[int], None] | None, workers: list[int]
) -> identify.FitStarts:
    """Several starting points fitted as tasks of ``engine`` (a Dask cluster: the fits are independent),
    each a self-contained :class:`~backend.ships.identification.estimate.Start` with what is left of the
    budget's deadline; the job's progress advances by each fit's runs as it arrives."""

    def fit_starts(
        problem: Problem, starts: Sequence[np.ndarray], lo: np.ndarray, hi: np.ndarray
    ) -> list[estimate.Fit]:
        tasks = [estimate.start_of(problem, x, lo, hi, budget.remaining_s) for x in starts]
        fits: list[estimate.Fit | None] = [None] * len(tasks)

        def consume(k: int, started: estimate.Started) -> None:
            fits[k] = started.fit
            problem.runs += started.runs
            if progress is not None:
                progress(started.runs)

        workers.append(engine.map(estimate.run_start, tasks, budget, consume))
        return [f for f in fits if f is not None]

    return fit_starts


def fit(
    req: IdentificationRequest,
    p: Plan,
    budget: work.Budget | None,
    progress: Callable[[int], None] | None,
    engine: Engine | None = None,
) -> Fitted:
    """The fit; with several starts and a remote ``engine`` (Dask) the starts are fitted there."""
    t0 = time.perf_counter()
    fit_starts: identify.FitStarts = identify.fit_here
    workers: list[int] = []
    if engine is not None and engine.remote and budget is not None and p.starts > 1:
        fit_starts = starts_on(engine, budget, progress, workers)
    with errors.physics():
        result = identify.identify(p, budget, progress, fit_starts)
    ms = (time.perf_counter() - t0) * 1000.0
    if workers and engine is not None:
        return Fitted(req, p, result, ms, engine.name, workers[0])
    return Fitted(req, p, result, ms)


def finish(fitted: Fitted, save: Saver, owner_sha256: str | None, token: str | None) -> bytes:
    """Store the identified ship (base + estimates, provenance in its notes) and write the answer;
    ``token`` the ship's delete token when answered at once (None: a job's, whose cancel token it is)."""
    p, result = fitted.plan, fitted.result
    name = fitted.request.save_as or f"{p.vessel.name} identified"
    saved = save(p.vessel.id, result.values, name, provenance(result), owner_sha256)
    return body(p, result, saved, fitted.compute_ms, token, fitted.engine, fitted.workers)


def planner(request_json: str) -> int:
    return plan(IdentificationRequest.model_validate_json(request_json)).typical_runs


def runner(save: Saver, engine: Engine | None = None) -> job.Runner:
    """The job worker's function (in the job's own thread: jobs never hold a compute slot); several
    starts go to ``engine`` when it is remote (a Dask cluster)."""

    def run(
        request_json: str, owner: str | None, budget: work.Budget, progress: Callable[[int], None]
    ) -> bytes:
        req = IdentificationRequest.model_validate_json(request_json)
        return finish(fit(req, plan(req), budget, progress, engine), save, owner, None)

    return run
