"""POST /dynamics: model exchange for other tools' integrators."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from backend.api import convert, errors
from backend.ships import simulate
from backend.ships.params import ParameterError
from shared_models import ErrorBody
from shared_models.dynamics import Derivative, DynamicsRequest, DynamicsResponse, Forces

router = APIRouter(prefix="/dynamics", tags=["dynamics"])
ERRORS: dict[int | str, dict[str, Any]] = {404: {"model": ErrorBody}, 422: {"model": ErrorBody}}
EXAMPLE = {
    "vessel": "naval_vessel",
    "state": {"u_m_s": 8.0, "v_m_s": 0.2, "p_rad_s": 0.0, "r_rad_s": -0.01, "phi_rad": 0.02, "psi_rad": 0.0},
    "rudder_rad": 0.1,
}


@router.post(
    "",
    summary="Evaluate the right-hand side",
    description="dx/dt and the hull forces at a state, for an integrator of your own.",
    responses=ERRORS,
    openapi_extra={"requestBody": {"content": {"application/json": {"example": EXAMPLE}}}},
)
def evaluate_dynamics(request: DynamicsRequest) -> DynamicsResponse:
    vessel = convert.vessel_for(request.vessel)
    s = request.state
    state = {"u": s.u_m_s, "v": s.v_m_s, "p": s.p_rad_s, "r": s.r_rad_s, "phi": s.phi_rad, "psi": s.psi_rad}
    try:
        out = simulate.evaluate(
            vessel,
            state,
            request.rudder_rad,
            approach_speed=request.approach_speed_m_s,
            overrides=request.parameters,
            scales=request.parameter_scale,
        )
    except ParameterError as err:
        raise convert.parameter_error(err) from None
    except simulate.InputError as err:
        raise errors.field_error(422, err.field, str(err)) from None
    d = out.derivative
    forces = (
        None
        if out.forces is None
        else Forces(X_N=out.forces[0], Y_N=out.forces[1], K_Nm=out.forces[2], N_Nm=out.forces[3])
    )
    return DynamicsResponse(
        vessel=vessel.id,
        derivative=Derivative(
            u_dot_m_s2=d["u"],
            v_dot_m_s2=d["v"],
            p_dot_rad_s2=d["p"],
            r_dot_rad_s2=d["r"],
            phi_dot_rad_s=d["phi"],
            psi_dot_rad_s=d["psi"],
            north_dot_m_s=d["north"],
            east_dot_m_s=d["east"],
        ),
        forces=forces,
    )
