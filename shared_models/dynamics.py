"""POST /dynamics: the model's right-hand side for other tools' own integrators (SI, radians)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from shared_models.common import Schema, unit

Finite = Annotated[float, Field(allow_inf_nan=False)]


class State(Schema):
    u_m_s: float = Field(allow_inf_nan=False, gt=0.0, le=50.0, json_schema_extra=unit("m/s"))
    v_m_s: float = Field(0.0, allow_inf_nan=False, ge=-50.0, le=50.0, json_schema_extra=unit("m/s"))
    p_rad_s: float = Field(0.0, allow_inf_nan=False, ge=-10.0, le=10.0, json_schema_extra=unit("rad/s"))
    r_rad_s: float = Field(0.0, allow_inf_nan=False, ge=-10.0, le=10.0, json_schema_extra=unit("rad/s"))
    phi_rad: float = Field(0.0, allow_inf_nan=False, ge=-1.5, le=1.5, json_schema_extra=unit("rad"))
    psi_rad: float = Field(0.0, allow_inf_nan=False, ge=-1e4, le=1e4, json_schema_extra=unit("rad"))


class DynamicsRequest(Schema):
    vessel: str
    state: State
    rudder_rad: float = Field(
        allow_inf_nan=False,
        ge=-1.5707963267948966,
        le=1.5707963267948966,
        description="Actual rudder angle (no steering machine); > 0 turns to port.",
        json_schema_extra=unit("rad"),
    )
    approach_speed_m_s: float | None = Field(
        None,
        gt=0.0,
        le=50.0,
        allow_inf_nan=False,
        description="Thrust balances straight running at this speed (null: the nominal speed).",
        json_schema_extra=unit("m/s"),
    )
    parameters: dict[str, Finite] = Field(default_factory=dict)
    parameter_scale: dict[str, Finite] = Field(default_factory=dict)


class Derivative(Schema):
    u_dot_m_s2: float
    v_dot_m_s2: float
    p_dot_rad_s2: float
    r_dot_rad_s2: float
    phi_dot_rad_s: float
    psi_dot_rad_s: float
    north_dot_m_s: float
    east_dot_m_s: float


class Forces(Schema):
    X_N: float = Field(description="Surge force on the hull (hydrodynamic, rudder, thrust).")
    Y_N: float
    K_Nm: float
    N_Nm: float


class DynamicsResponse(Schema):
    vessel: str
    derivative: Derivative
    forces: Forces | None = Field(description="Without the rigid-body Coriolis terms.")
