"""POST /dynamics: the model's right-hand side for other tools' own integrators (SI, radians).

A vessel has the states it has: a 3-DOF ship no roll rate or heel, a Nomoto model no surge or sway. A state
the vessel does not have must not be given (other than 0); its derivative is null (absent, not zero).
States not given are those of straight running at the approach speed (a shaft speed at its equilibrium).
"""

from __future__ import annotations

from pydantic import Field

from shared_models.common import (
    MIN_SPEED_NOTE,
    Finite,
    ParameterName,
    Schema,
    VesselId,
    overrides_field,
    unit,
)
from shared_models.environment import EnvironmentSpec


class State(Schema):
    u_m_s: float | None = Field(
        None,
        allow_inf_nan=False,
        gt=0.0,
        le=50.0,
        description="Surge velocity u (body x, forward); null: the approach speed. Not for a Nomoto model. "
        "The speed through the water sqrt(u^2 + v^2) must be at least 5 % of the approach speed (below it a "
        "run stops as diverged), else 422.",
        json_schema_extra=unit("m/s"),
    )
    v_m_s: float = Field(
        0.0,
        allow_inf_nan=False,
        ge=-50.0,
        le=50.0,
        description="Sway velocity v (body y, > 0 to starboard).",
        json_schema_extra=unit("m/s"),
    )
    p_rad_s: float = Field(
        0.0,
        allow_inf_nan=False,
        ge=-10.0,
        le=10.0,
        description="Roll rate p (> 0 rolling starboard side down).",
        json_schema_extra=unit("rad/s"),
    )
    r_rad_s: float = Field(
        0.0,
        allow_inf_nan=False,
        ge=-10.0,
        le=10.0,
        description="Yaw rate r (> 0 turning to starboard).",
        json_schema_extra=unit("rad/s"),
    )
    phi_rad: float = Field(
        0.0,
        allow_inf_nan=False,
        ge=-1.5,
        le=1.5,
        description="Roll (heel) angle phi (> 0 starboard side down).",
        json_schema_extra=unit("rad"),
    )
    psi_rad: float = Field(
        0.0,
        allow_inf_nan=False,
        ge=-1e4,
        le=1e4,
        description="Heading psi, unwrapped (> 0 turned to starboard from north).",
        json_schema_extra=unit("rad"),
    )
    north_m: float = Field(
        0.0,
        allow_inf_nan=False,
        ge=-1e7,
        le=1e7,
        description="North position (where the waves' phase is taken).",
        json_schema_extra=unit("m"),
    )
    east_m: float = Field(
        0.0,
        allow_inf_nan=False,
        ge=-1e7,
        le=1e7,
        description="East position.",
        json_schema_extra=unit("m"),
    )


class DynamicsRequest(Schema):
    vessel: VesselId
    state: State = Field(description="The state at which the right-hand side is evaluated.")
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
        description="Thrust balances straight running at this speed (null: the nominal speed)."
        + MIN_SPEED_NOTE,
        json_schema_extra=unit("m/s"),
    )
    parameters: dict[ParameterName, Finite] = overrides_field(
        "Absolute parameter overrides by name, each in its unit (see GET /api/v1/vessels/{id})."
    )
    parameter_scale: dict[ParameterName, Finite] = overrides_field(
        "Multipliers by parameter name, applied after `parameters`."
    )
    environment: EnvironmentSpec | None = Field(
        None,
        description="Current, wind and waves at the state: the current adds to the track's derivatives, the "
        "wind and wave loads to the accelerations (null: calm water).",
    )
    time_s: float = Field(
        0.0,
        ge=0.0,
        le=1e6,
        allow_inf_nan=False,
        description="Time of the evaluation: the waves' clock (the same sea as a run's at this time).",
        json_schema_extra=unit("s"),
    )


_ABSENT = " Null: the model has no such state (no surge/sway in a Nomoto model, no roll in a 3-DOF one)."


class Derivative(Schema):
    u_dot_m_s2: float | None = Field(
        None, description="Surge acceleration du/dt." + _ABSENT, json_schema_extra=unit("m/s^2")
    )
    v_dot_m_s2: float | None = Field(
        None, description="Sway acceleration dv/dt." + _ABSENT, json_schema_extra=unit("m/s^2")
    )
    p_dot_rad_s2: float | None = Field(
        None, description="Roll acceleration dp/dt." + _ABSENT, json_schema_extra=unit("rad/s^2")
    )
    r_dot_rad_s2: float = Field(description="Yaw acceleration dr/dt.", json_schema_extra=unit("rad/s^2"))
    phi_dot_rad_s: float | None = Field(
        None, description="dphi/dt = p." + _ABSENT, json_schema_extra=unit("rad/s")
    )
    psi_dot_rad_s: float = Field(description="dpsi/dt = r cos(phi).", json_schema_extra=unit("rad/s"))
    north_dot_m_s: float = Field(description="Northward velocity of the ship.", json_schema_extra=unit("m/s"))
    east_dot_m_s: float = Field(description="Eastward velocity of the ship.", json_schema_extra=unit("m/s"))
    other: dict[str, float] = Field(
        default_factory=dict,
        description="Derivatives of the vessel's other states, by state name (SI): 'n' the shaft "
        "acceleration (1/s^2) of Son & Nomoto's container ship, 'q' of a second-order Nomoto model.",
    )


class Forces(Schema):
    X_N: float = Field(
        description="Surge force on the hull (hydrodynamic, rudder, thrust).", json_schema_extra=unit("N")
    )
    Y_N: float = Field(
        description="Sway force on the hull (body y, > 0 to starboard).", json_schema_extra=unit("N")
    )
    K_Nm: float = Field(
        description="Roll moment on the hull, restoring moment included (> 0 heels starboard side down).",
        json_schema_extra=unit("N m"),
    )
    N_Nm: float = Field(
        description="Yaw moment on the hull (> 0 turns the bow to starboard).", json_schema_extra=unit("N m")
    )


class DynamicsResponse(Schema):
    vessel: str = Field(description="Vessel id.")
    derivative: Derivative = Field(description="Time derivative of each state (SI, rad).")
    forces: Forces | None = Field(
        description="Forces and moments on the hull at the state, without the rigid-body Coriolis terms "
        "(null for a vessel that does not expose them)."
    )
    environment_forces: Forces | None = Field(
        None,
        description="The wind and wave loads at the state and time (Blendermann wind, first-order waves), "
        "included in the derivative; null without wind or waves.",
    )
