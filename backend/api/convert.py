"""The single seam between ``shared_models`` (degrees, API names) and ``backend.ships`` (SI, radians)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Literal, TypeVar

import numpy as np

from backend.api import errors, jobs
from backend.ships import commands, linearize, manoeuvres, sensitivity, simulate
from backend.ships.params import ParameterError
from backend.ships.vessels import UnknownVesselError, get_vessel
from backend.ships.vessels.base import Vessel
from shared_models import ParameterInfo, SteeringInfo, VesselDetail, VesselSummary
from shared_models.dynamics import Derivative, DynamicsRequest, DynamicsResponse, Forces
from shared_models.linearization import (
    Bode,
    Comparison,
    Decoupled,
    FrequencyResponse,
    LinearizationRequest,
    LinearizationResponse,
    NomotoOut,
    RollMode,
    Subsystem,
    TransferFunctionOut,
    TransferFunctions,
)
from shared_models.manoeuvres import Criterion as CriterionOut
from shared_models.manoeuvres import HeadingMark as HeadingMarkOut
from shared_models.manoeuvres import (
    ManoeuvreMetrics,
    ManoeuvreRequest,
    ManoeuvreResponse,
    ManoeuvreSettings,
    ReportRequest,
    ReportResponse,
)
from shared_models.manoeuvres import Overshoot as OvershootOut
from shared_models.manoeuvres import SpiralPoint as SpiralPointOut
from shared_models.sensitivity import (
    SensitivityBaseline,
    SensitivityColumn,
    SensitivityJob,
    SensitivityLimits,
    SensitivityOptions,
    SensitivityRequest,
    SensitivityResponse,
    SensitivityRow,
    SensitivitySummaryRow,
    SensitivityTest,
)
from shared_models.simulation import (
    ChirpCommand,
    Series,
    SimulationRequest,
    SimulationResponse,
    SineCommand,
    StepCommand,
    Summary,
    ZigZagCommand,
)

_DEG = 180.0 / math.pi
T = TypeVar("T")


def vessel_summary(v: Vessel) -> VesselSummary:
    return VesselSummary(
        id=v.id,
        name=v.name,
        description=v.description,
        length_m=v.length,
        nominal_speed_m_s=v.nominal_speed,
        dof=v.dof,
        source=v.source,
        hull_style=v.hull_style,  # type: ignore[arg-type]  # one of the Literal's values (a test checks)
    )


def vessel_detail(v: Vessel) -> VesselDetail:
    published = v.table.published
    max_angle, max_rate, tau = v.steering_defaults()
    return VesselDetail(
        **vessel_summary(v).model_dump(),
        parameters=[
            ParameterInfo(
                name=p.name,
                symbol=p.symbol,
                value=published[p.name],
                unit=p.unit,
                description=p.description,
                source=p.source,
                group=p.group,
                derived=p.derived is not None,
            )
            for p in v.table
        ],
        steering=SteeringInfo(max_angle_deg=max_angle, max_rate_deg_s=max_rate, time_constant_s=tau),
        references=list(v.references),
    )


# --- simulations -------------------------------------------------------------------------------------

_COMMAND_FIELDS = {  # physics field -> API field, per command kind
    "angle": "angle_deg",
    "start": "start_s",
    "amplitude": "amplitude_deg",
    "period": "period_s",
    "bias": "bias_deg",
    "amplitude + bias": "amplitude_deg",
    "period_start": "period_start_s",
    "period_end": "period_end_s",
    "sweep": "start_s",
    "heading": "heading_deg",
    "time": "time_s",
}
_STEERING_PARAMETERS = {
    "max_angle_deg": "delta_max",
    "max_rate_deg_s": "delta_dot_max",
    "time_constant_s": "T_delta",
}
_SERIES = {  # API series name -> (physics series, factor)
    "surge_m_s": ("u", 1.0),
    "sway_m_s": ("v", 1.0),
    "speed_m_s": ("speed", 1.0),
    "roll_rate_deg_s": ("p", _DEG),
    "yaw_rate_deg_s": ("r", _DEG),
    "heel_deg": ("phi", _DEG),
    "heading_deg": ("psi", _DEG),
    "north_m": ("north", 1.0),
    "east_m": ("east", 1.0),
    "shaft_speed_rpm": ("n", 60.0),
    "rudder_deg": ("delta", _DEG),
    "rudder_command_deg": ("delta_c", _DEG),
}


def command(req: SimulationRequest) -> commands.Command:
    """The physics command (radians) for the request's rudder command."""
    r = req.rudder
    rad = math.radians
    try:
        if isinstance(r, StepCommand):
            return commands.Step(rad(r.angle_deg), r.start_s)
        if isinstance(r, SineCommand):
            return commands.Sine(rad(r.amplitude_deg), r.period_s, rad(r.bias_deg), r.start_s)
        if isinstance(r, ChirpCommand):
            sweep = req.duration_s - r.start_s
            if sweep <= 0:
                raise errors.field_error(
                    422, "rudder.start_s", "the chirp must start before the end of the run"
                )
            return commands.Chirp(rad(r.amplitude_deg), r.period_start_s, r.period_end_s, sweep, r.start_s)
        if isinstance(r, ZigZagCommand):
            return commands.ZigZag(rad(r.angle_deg), rad(r.heading_deg), r.first == "port", r.start_s)
        return commands.TimeSeries(tuple(r.time_s), tuple(rad(a) for a in r.angle_deg))
    except commands.CommandError as err:
        raise errors.field_error(
            422, f"rudder.{_COMMAND_FIELDS.get(err.field, err.field)}", str(err)
        ) from None


def overrides(req: SimulationRequest | ManoeuvreSettings) -> dict[str, float]:
    """Absolute parameter overrides, with the ``steering`` block mapped onto the steering parameters."""
    out = dict(req.parameters)
    if req.steering is not None:
        for api_name, param in _STEERING_PARAMETERS.items():
            value = getattr(req.steering, api_name)
            if value is None:
                continue
            if param in out:
                raise errors.field_error(
                    422, f"steering.{api_name}", f"also given as parameters[{param!r}]; give it once"
                )
            out[param] = value
    return out


def run_simulation(req: SimulationRequest) -> SimulationResponse:
    """Validate against the vessel, run the physics, convert the result. Raises :class:`errors.ApiError`."""
    vessel = vessel_for(req.vessel)
    t0 = time.perf_counter()
    try:
        result = simulate.simulate(
            vessel,
            command(req),
            duration=req.duration_s,
            sample_time=req.sample_time_s,
            speed=req.initial_speed_m_s,
            overrides=overrides(req),
            scales=req.parameter_scale,
            initial_heel=math.radians(req.initial_heel_deg),
            model=req.model,
            linear_method=req.linear_method,
        )
    except ParameterError as err:
        raise parameter_error(err) from None
    except simulate.InputError as err:
        field = {
            "duration": "duration_s",
            "sample_time": "sample_time_s",
            "speed": "initial_speed_m_s",
            "initial_heel": "initial_heel_deg",
        }.get(err.field, f"parameters.{err.field}")
        raise errors.field_error(422, field, str(err)) from None
    except (ValueError, np.linalg.LinAlgError, FloatingPointError) as err:
        raise errors.field_error(
            422, "parameters", f"no model can be built from these parameters: {err}"
        ) from None
    compute_ms = 1e3 * (time.perf_counter() - t0)
    return simulation_response(req, result, compute_ms)


def parameter_error(err: ParameterError) -> errors.ApiError:
    """422 naming ``parameters.<name>`` or ``parameter_scale.<name>`` and listing the valid names."""
    where = "parameter_scale" if "parameter_scale" in str(err) else "parameters"
    return errors.ApiError(422, str(err), [{"field": f"{where}.{err.field}", "message": str(err)}])


def vessel_for(vessel_id: str) -> Vessel:
    try:
        return get_vessel(vessel_id)
    except UnknownVesselError as err:
        raise errors.field_error(404, "vessel", str(err)) from None


def series_of(result: simulate.SimulationResult) -> Series:
    """The API series (degrees) of a run; a channel the vessel does not have stays absent."""
    series: dict[str, list[float]] = {}
    for api_name, (name, factor) in _SERIES.items():
        if name in result.series:
            series[api_name] = (result.series[name] * factor).tolist()
    return Series(**series)


def simulation_response(
    req: SimulationRequest, result: simulate.SimulationResult, compute_ms: float
) -> SimulationResponse:
    s = result.series
    summary = Summary(
        max_abs_heel_deg=float(np.max(np.abs(s["phi"]))) * _DEG if "phi" in s and s["phi"].size else None,
        final_heading_deg=float(s["psi"][-1]) * _DEG if "psi" in s and s["psi"].size else None,
        final_yaw_rate_deg_s=float(s["r"][-1]) * _DEG if "r" in s and s["r"].size else None,
        min_speed_m_s=float(np.min(s["speed"])) if "speed" in s and s["speed"].size else None,
    )
    return SimulationResponse(
        vessel=result.vessel,
        model=req.model,
        status="ok" if result.status == "ok" else "diverged",
        message=result.message,
        diverged_at_s=result.diverged_at,
        time_s=result.time.tolist(),
        series=series_of(result),
        summary=summary,
        compute_ms=compute_ms,
    )


def series_table(resp: SimulationResponse) -> dict[str, list[float]]:
    """``time_s`` and every present series, in the response's order (for CSV and .mat exports)."""
    table = {"time_s": resp.time_s}
    for name, values in resp.series.model_dump(exclude_none=True).items():
        table[name] = values
    return table


# --- manoeuvres --------------------------------------------------------------------------------------

_MANOEUVRE_FIELDS = {
    "rudder": "rudder_deg",
    "heading": "heading_deg",
    "hold": "hold_s",
    "angles": "spiral_angles_deg",
    "side": "side",
    "kind": "kind",
    "speed": "speed_m_s",
    "approach": "approach_s",
    "sample_time": "sample_time_s",
}


def _setup(req: ManoeuvreSettings) -> manoeuvres.Setup:
    return manoeuvres.Setup(
        vessel_for(req.vessel),
        speed=req.speed_m_s,
        overrides=overrides(req),
        scales=req.parameter_scale,
        approach=req.approach_s,
        sample_time=req.sample_time_s,
    )


def _physics_errors(fn: Callable[[], T]) -> T:
    """Run ``fn``, turning the physics' input errors into 4xx naming the request's field."""
    try:
        return fn()
    except manoeuvres.ManoeuvreError as err:
        raise errors.field_error(422, _MANOEUVRE_FIELDS.get(err.field, err.field), str(err)) from None
    except ParameterError as err:
        raise parameter_error(err) from None
    except simulate.InputError as err:
        field = "speed_m_s" if err.field == "speed" else f"parameters.{err.field}"
        raise errors.field_error(422, field, str(err)) from None
    except (ValueError, np.linalg.LinAlgError, FloatingPointError) as err:
        raise errors.field_error(
            422, "parameters", f"no model can be built from these parameters: {err}"
        ) from None


def _deg(x: float | None) -> float | None:
    return None if x is None else x * _DEG


def _metrics(o: manoeuvres.Outcome) -> ManoeuvreMetrics:
    out: dict[str, object] = {}
    tm = o.turning
    if tm is not None:
        out.update(
            advance_m=tm.advance,
            transfer_m=tm.transfer,
            tactical_diameter_m=tm.tactical_diameter,
            steady_turning_diameter_m=tm.steady_diameter,
            steady_turning_diameter_from_rates_m=tm.steady_diameter_from_rates,
            steady_yaw_rate_deg_s=_deg(tm.steady_yaw_rate),
            steady_speed_m_s=tm.steady_speed,
            speed_loss_percent=None if tm.speed_loss is None else 100.0 * tm.speed_loss,
            steady_drift_angle_deg=_deg(tm.steady_drift_angle),
            steady_heel_deg=_deg(tm.steady_heel),
            steady_pivot_point_m=tm.steady_pivot_point,
            heading_marks=[
                HeadingMarkOut(
                    heading_change_deg=m.change * _DEG,
                    time_s=m.time,
                    speed_m_s=m.speed,
                    advance_m=m.advance,
                    transfer_m=m.transfer,
                )
                for m in tm.marks
            ],
        )
    if o.max_heel is not None:  # the largest heel after the rudder order, for every manoeuvre
        out.update(max_heel_deg=o.max_heel[0] * _DEG, max_heel_time_s=o.max_heel[1])
    it = o.initial
    if it is not None:
        out.update(
            initial_turning_time_s=it.time,
            initial_turning_distance_m=it.distance,
            initial_turning_advance_m=it.advance,
        )
    zz = o.zigzag
    if zz is not None:
        angles = [x.angle * _DEG for x in zz.overshoots]
        out.update(
            first_overshoot_deg=angles[0] if len(angles) > 0 else None,
            second_overshoot_deg=angles[1] if len(angles) > 1 else None,
            third_overshoot_deg=angles[2] if len(angles) > 2 else None,
            overshoots=[
                OvershootOut(
                    index=x.index,
                    angle_deg=x.angle * _DEG,
                    time_s=x.time,
                    heading_change_deg=x.heading * _DEG,
                )
                for x in zz.overshoots
            ],
            reversal_times_s=list(zz.reversals),
            zigzag_initial_turning_time_s=zz.initial_turning_time,
            time_to_check_yaw_s=zz.time_to_check_yaw,
            zigzag_period_s=zz.period,
        )
    po = o.pullout
    if po is not None:
        out.update(
            pullout_steady_yaw_rate_deg_s=po.steady_yaw_rate * _DEG,
            residual_yaw_rate_deg_s=po.residual_yaw_rate * _DEG,
        )
    if o.spiral:
        out["spiral"] = [
            SpiralPointOut(
                rudder_deg=p.rudder * _DEG,
                yaw_rate_deg_s=p.yaw_rate * _DEG,
                branch="down" if p.branch == "down" else "up",
                drift_deg_s=p.drift * _DEG,
            )
            for p in o.spiral
        ]
    if o.hysteresis is not None:
        out.update(
            hysteresis_width_deg=o.hysteresis.width * _DEG,
            hysteresis_height_deg_s=o.hysteresis.height * _DEG,
            hysteresis_rudder_deg=[d * _DEG for d in o.hysteresis.loop_rudder],
            hysteresis_unsettled_rudder_deg=[d * _DEG for d in o.hysteresis.unsettled_rudder],
        )
    return ManoeuvreMetrics.model_validate(out, strict=False)


def _criteria(items: Sequence[manoeuvres.Criterion]) -> list[CriterionOut]:
    return [
        CriterionOut(
            name=c.name, value=c.value, limit=c.limit, unit=c.unit, passed=c.passed, reference=c.reference
        )
        for c in items
    ]


def _manoeuvre_response(
    setup: manoeuvres.Setup, o: manoeuvres.Outcome, with_series: bool, compute_ms: float
) -> ManoeuvreResponse:
    return ManoeuvreResponse(
        vessel=setup.vessel.id,
        kind=o.kind,  # type: ignore[arg-type]  # one of KINDS
        side="port" if o.side == "port" else "starboard",
        rudder_deg=o.rudder * _DEG,
        heading_deg=_deg(o.heading),
        speed_m_s=setup.approach_speed,
        length_m=setup.vessel.length,
        l_over_v_s=setup.l_over_v,
        execute_s=o.t_execute,
        status="ok" if o.result.status == "ok" else "diverged",
        messages=list(o.messages),
        time_s=o.result.time.tolist() if with_series else None,
        series=series_of(o.result) if with_series else None,
        metrics=_metrics(o),
        criteria=_criteria(o.criteria),
        compute_ms=compute_ms,
    )


_APPLIES_TO = {  # request field -> the kinds that use it
    "rudder_deg": ("turning_circle", "zigzag", "initial_turning", "pullout"),
    "heading_deg": ("zigzag",),
    "hold_s": ("pullout", "spiral"),
    "spiral_angles_deg": ("spiral",),
}


def run_manoeuvre(req: ManoeuvreRequest) -> ManoeuvreResponse:
    for name, kinds in _APPLIES_TO.items():  # a setting the manoeuvre would ignore is an error, not a no-op
        if getattr(req, name) is not None and req.kind not in kinds:
            raise errors.field_error(
                422, name, f"{name} does not apply to a {req.kind}; it is used by: {', '.join(kinds)}"
            )
    t0 = time.perf_counter()
    setup = _physics_errors(lambda: _setup(req))
    rad = math.radians
    outcome = _physics_errors(
        lambda: manoeuvres.run(
            req.kind,
            setup,
            side=req.side,
            rudder=None if req.rudder_deg is None else rad(req.rudder_deg),
            heading=None if req.heading_deg is None else rad(req.heading_deg),
            hold=req.hold_s,
            angles=None if req.spiral_angles_deg is None else tuple(rad(a) for a in req.spiral_angles_deg),
        )
    )
    return _manoeuvre_response(setup, outcome, True, 1e3 * (time.perf_counter() - t0))


def run_report(req: ReportRequest) -> ReportResponse:
    t0 = time.perf_counter()
    setup = _physics_errors(lambda: _setup(req))
    rep = _physics_errors(lambda: manoeuvres.standard_report(setup))
    return ReportResponse(
        vessel=setup.vessel.id,
        speed_m_s=setup.approach_speed,
        length_m=setup.vessel.length,
        l_over_v_s=setup.l_over_v,
        manoeuvres=[_manoeuvre_response(setup, o, req.include_series, 0.0) for o in rep.outcomes],
        criteria=_criteria(rep.criteria),
        notes=list(rep.notes),
        compute_ms=1e3 * (time.perf_counter() - t0),
    )


# --- linearizations ----------------------------------------------------------------------------------


def _c(z: complex) -> list[float]:
    return [float(z.real), float(z.imag)]


def _tf(tf: linearize.TransferFunction) -> TransferFunctionOut:
    return TransferFunctionOut(
        num=tf.num.tolist(),
        den=tf.den.tolist(),
        zeros=[_c(z) for z in tf.zeros],
        poles=[_c(p) for p in tf.poles],
        gain=tf.gain,
        non_minimum_phase=tf.non_minimum_phase,
    )


def _subsystem(states: list[str], pair: tuple[np.ndarray, np.ndarray]) -> Subsystem:
    A, B = pair
    return Subsystem(
        states=states, A=A.tolist(), B=B.tolist(), eigenvalues=[_c(e) for e in np.linalg.eigvals(A)]
    )


def run_linearization(req: LinearizationRequest) -> LinearizationResponse:
    vessel = vessel_for(req.vessel)
    t0 = time.perf_counter()
    try:
        values = vessel.table.resolve(req.parameters, req.parameter_scale)
        speed = values["U_nom"] if req.speed_m_s is None else req.speed_m_s
        an = linearize.analyse(vessel, values, speed, req.method, req.n_frequencies)
        other_method: Literal["numeric", "analytic"] = "analytic" if req.method == "numeric" else "numeric"
        try:
            other = linearize.linearize(vessel, values, speed, other_method)
        except ValueError:
            other = None  # no analytic model for this vessel
    except ParameterError as err:
        raise parameter_error(err) from None
    except (ValueError, np.linalg.LinAlgError, FloatingPointError) as err:
        raise errors.field_error(422, "parameters", f"no linear model for these parameters: {err}") from None
    n = len(an.states)
    A, B = an.model.A, an.model.B.reshape(n, 1)
    comparison = None
    if other is not None:
        oA, oB = other.A, other.B.reshape(n, 1)
        scale = max(float(np.max(np.abs(oA))), float(np.max(np.abs(oB))), 1e-300)
        comparison = Comparison(
            other_method=other_method,
            A=oA.tolist(),
            B=oB.tolist(),
            A_difference=(A - oA).tolist(),
            B_difference=(B - oB).tolist(),
            max_relative_difference=max(float(np.max(np.abs(A - oA))), float(np.max(np.abs(B - oB)))) / scale,
        )
    mode = an.roll_mode
    nm = an.nomoto
    bode = {
        k: Bode(magnitude_db=m.tolist(), phase_deg=p.tolist()) for k, (m, p) in an.frequency_response.items()
    }
    return LinearizationResponse(
        vessel=vessel.id,
        speed_m_s=speed,
        method=req.method,
        states=list(an.states),
        inputs=["delta"],
        units="SI, rad",
        A=A.tolist(),
        B=B.tolist(),
        eigenvalues=[_c(e) for e in an.eigenvalues],
        roll_mode=None
        if mode is None
        else RollMode(
            eigenvalue=_c(mode.eigenvalue),
            natural_frequency_rad_s=mode.natural_frequency,
            damping_ratio=mode.damping_ratio,
            period_s=mode.period,
            period_formula_s=an.roll_period_formula,
        ),
        transfer_functions=TransferFunctions(**{k: _tf(tf) for k, tf in an.transfer_functions.items()}),
        nomoto=None
        if nm is None
        else NomotoOut(
            order=nm.order,
            K_1_s=nm.K,
            T1_s=nm.T1,
            T2_s=nm.T2 if nm.order == 2 else None,
            T3_s=nm.T3 if nm.order == 2 else None,
            T_s=nm.T,
        ),
        pivot_point_m=an.pivot_point,
        pivot_point_decoupled_m=an.pivot_point_decoupled,
        pivot_point_coupled_m=an.pivot_point_coupled,
        decoupled=Decoupled(
            roll=None if an.roll_subsystem is None else _subsystem(["p", "phi"], an.roll_subsystem),
            sway_yaw=_subsystem(list(an.sway_yaw_states), an.sway_yaw_subsystem),
        ),
        comparison=comparison,
        frequency_response=FrequencyResponse(omega_rad_s=an.omega.tolist(), **bode),
        compute_ms=1e3 * (time.perf_counter() - t0),
    )


# --- sensitivity -------------------------------------------------------------------------------------

_STUDY_FIELDS = {"duration": "duration_s", "sample_time": "sample_time_s", "speed": "speed_m_s"}


def sensitivity_study(req: SensitivityRequest) -> sensitivity.Study:
    """The validated study of a request; 404 for an unknown vessel, 422 naming the field otherwise."""
    vessel = vessel_for(req.vessel)
    try:
        return sensitivity.plan(
            vessel,
            req.parameters,
            req.changes_percent,
            req.tests,
            duration=req.duration_s,
            sample_time=req.sample_time_s,
            speed=req.speed_m_s,
        )
    except sensitivity.StudyError as err:
        raise errors.field_error(422, _STUDY_FIELDS.get(err.field, err.field), str(err)) from None


def run_sensitivity(study: sensitivity.Study, rank_by: str) -> SensitivityResponse:
    """The whole study at once (call it off the event loop)."""
    t0 = time.perf_counter()
    try:
        result = sensitivity.run_study(study, rank_by)
    except (simulate.InputError, ValueError, np.linalg.LinAlgError, FloatingPointError) as err:
        raise errors.field_error(
            422, "parameters", f"no model can be built for one of the changes: {err}"
        ) from None
    return sensitivity_response(
        study, rank_by, result.baselines, result.rows, 1e3 * (time.perf_counter() - t0)
    )


def _opt(x: float | None) -> float | None:
    return None if x is None else float(x)


def _test_info(name: str) -> SensitivityTest:
    return SensitivityTest(name=name, description=sensitivity.TESTS[name].description)  # type: ignore[arg-type]


def sensitivity_response(
    study: sensitivity.Study,
    rank_by: str,
    baselines: Sequence[sensitivity.Baseline],
    rows: Sequence[sensitivity.Row],
    compute_ms: float,
) -> SensitivityResponse:
    """Rows, baselines and the Tables 1-2 summary (of the parameters complete so far) as the schema."""
    table = study.vessel.table
    summary = [
        SensitivitySummaryRow(
            rank=s.rank,
            test=s.test,  # type: ignore[arg-type]
            parameter=s.parameter,
            symbol=table[s.parameter].symbol,
            influence_percent=_opt(s.influence),
            diverged=s.diverged,
            columns=[
                SensitivityColumn(
                    change_percent=c.magnitude,
                    J_roll_percent=_opt(c.J_roll),
                    J_roll_minus_percent=_opt(c.J_roll_minus),
                    J_roll_plus_percent=_opt(c.J_roll_plus),
                    J_steering_percent=_opt(c.J_steering),
                    J_steering_minus_percent=_opt(c.J_steering_minus),
                    J_steering_plus_percent=_opt(c.J_steering_plus),
                )
                for c in s.columns
            ],
        )
        for s in sensitivity.summarize(study, rows, rank_by)
    ]
    return SensitivityResponse(
        vessel=study.vessel.id,
        speed_m_s=study.speed,
        duration_s=study.duration,
        sample_time_s=study.sample_time,
        parameters=list(study.parameters),
        changes_percent=list(study.changes_percent),
        tests=[_test_info(t) for t in study.tests],
        rank_by=rank_by,  # type: ignore[arg-type]
        runs=study.n_runs,
        baselines=[
            SensitivityBaseline(
                test=b.test,  # type: ignore[arg-type]
                status=b.status,  # type: ignore[arg-type]
                message=b.message,
                roll_sum=_opt(b.roll_sum),
                steering_sum=_opt(b.steering_sum),
            )
            for b in baselines
        ],
        rows=[sensitivity_row(r) for r in rows],
        summary=summary,
        compute_ms=compute_ms,
    )


def sensitivity_row(r: sensitivity.Row) -> SensitivityRow:
    return SensitivityRow(
        parameter=r.parameter,
        test=r.test,  # type: ignore[arg-type]
        change_percent=r.change_percent,
        J_roll_percent=_opt(r.J_roll),
        J_steering_percent=_opt(r.J_steering),
        roll_change_percent=_opt(r.roll_change),
        steering_change_percent=_opt(r.steering_change),
        status=r.status,  # type: ignore[arg-type]
        message=r.message,
    )


def sensitivity_job(view: jobs.JobView, expires_in_s: float | None) -> SensitivityJob:
    """A job's state; ``rows`` from ``view.rows_from`` on, the summary over every complete parameter."""
    base = sensitivity_response(view.study, view.rank_by, view.baselines, view.rows, 1e3 * view.compute_s)
    fields = dict(base)  # the field values themselves (nested models stay models)
    fields["rows"] = base.rows[view.rows_from :]
    return SensitivityJob(
        **fields,
        job_id=view.id,
        status=view.status,  # type: ignore[arg-type]
        progress=view.progress,
        runs_done=view.runs_done,
        rows_offset=view.rows_from,
        rows_total=len(view.rows),
        message=view.message,
        expires_in_s=expires_in_s,
    )


def sensitivity_options(
    vessel_id: str, settings: jobs.SensitivitySettings, max_pending_jobs: int
) -> SensitivityOptions:
    vessel = vessel_for(vessel_id)
    return SensitivityOptions(
        vessel=vessel.id,
        default_parameters=list(sensitivity.default_parameters(vessel)),
        parameters=list(vessel.table.names),
        default_changes_percent=list(sensitivity.DEFAULT_CHANGES_PERCENT),
        tests=[_test_info(t) for t in sensitivity.TESTS],
        limits=SensitivityLimits(
            max_runs=sensitivity.MAX_RUNS,
            max_steps=sensitivity.MAX_STEPS,
            sync_max_runs=settings.sync_max_runs,
            sync_max_steps=settings.sync_max_steps,
            max_pending_jobs=max_pending_jobs,
        ),
    )


# --- dynamics ----------------------------------------------------------------------------------------

_STATE_FIELDS = {  # API state field -> (physics state, API derivative field)
    "u_m_s": ("u", "u_dot_m_s2"),
    "v_m_s": ("v", "v_dot_m_s2"),
    "p_rad_s": ("p", "p_dot_rad_s2"),
    "r_rad_s": ("r", "r_dot_rad_s2"),
    "phi_rad": ("phi", "phi_dot_rad_s"),
    "psi_rad": ("psi", "psi_dot_rad_s"),
}
_POSITION = {"north": "north_dot_m_s", "east": "east_dot_m_s"}


def run_dynamics(req: DynamicsRequest) -> DynamicsResponse:
    """The right-hand side at the request's state; a state the vessel lacks is refused if given (other
    than 0) and its derivative is null. States not given are those of straight running."""
    vessel = vessel_for(req.vessel)
    state: dict[str, float] = {}
    for api_name, (name, _) in _STATE_FIELDS.items():
        value = getattr(req.state, api_name)
        if value is None or (api_name not in req.state.model_fields_set and value == 0.0):
            continue
        if name not in vessel.state_names:
            if value == 0.0 and name != "u":
                continue  # a frozen degree of freedom at zero is consistent with the model
            raise errors.field_error(
                422,
                f"state.{api_name}",
                f"{vessel.id} has no state {name!r}; its states: {', '.join(vessel.state_names)}",
            )
        state[name] = value
    try:
        out = simulate.evaluate(
            vessel,
            state,
            req.rudder_rad,
            approach_speed=req.approach_speed_m_s,
            overrides=req.parameters,
            scales=req.parameter_scale,
        )
    except ParameterError as err:
        raise parameter_error(err) from None
    except simulate.InputError as err:
        raise errors.field_error(422, err.field, str(err)) from None
    except (ValueError, FloatingPointError) as err:
        raise errors.field_error(
            422, "parameters", f"no model can be built from these parameters: {err}"
        ) from None
    d = out.derivative
    named = {field: d.get(name) for name, field in [*_STATE_FIELDS.values(), *_POSITION.items()]}
    known = {name for name, _ in _STATE_FIELDS.values()} | set(_POSITION)
    if any(not math.isfinite(x) for x in d.values()):
        raise errors.field_error(422, "state", "the right-hand side is not finite at this state")
    forces = (
        None
        if out.forces is None
        else Forces(X_N=out.forces[0], Y_N=out.forces[1], K_Nm=out.forces[2], N_Nm=out.forces[3])
    )
    return DynamicsResponse(
        vessel=vessel.id,
        derivative=Derivative.model_validate(
            {**named, "other": {n: x for n, x in d.items() if n not in known}}
        ),
        forces=forces,
    )
