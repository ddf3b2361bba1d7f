"""The single seam between ``shared_models`` (degrees, API names) and ``backend.ships`` (SI, radians)."""

from __future__ import annotations

import math
import time
from typing import Literal

import numpy as np

from backend.api import errors
from backend.ships import commands, linearize, simulate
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


def vessel_summary(v: Vessel) -> VesselSummary:
    return VesselSummary(
        id=v.id,
        name=v.name,
        description=v.description,
        length_m=v.length,
        nominal_speed_m_s=v.nominal_speed,
        dof=v.dof,
        source=v.source,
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


def overrides(req: SimulationRequest) -> dict[str, float]:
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


def simulation_response(
    req: SimulationRequest, result: simulate.SimulationResult, compute_ms: float
) -> SimulationResponse:
    series: dict[str, list[float]] = {}
    for api_name, (name, factor) in _SERIES.items():
        if name in result.series:
            series[api_name] = (result.series[name] * factor).tolist()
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
        series=Series(**series),
        summary=summary,
        compute_ms=compute_ms,
    )


def series_table(resp: SimulationResponse) -> dict[str, list[float]]:
    """``time_s`` and every present series, in the response's order (for CSV and .mat exports)."""
    table = {"time_s": resp.time_s}
    for name, values in resp.series.model_dump(exclude_none=True).items():
        table[name] = values
    return table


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
