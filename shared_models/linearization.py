"""POST /linearizations: the linear sway-roll-yaw model about straight running and its analysis.

Matrices, poles and zeros are SI with radians (control convention), as ``units`` says; complex numbers
are ``[re, im]`` pairs. A quantity undefined for the given parameters (a singular steady state, complex
sway-yaw poles for Nomoto, GM <= 0 for T0) is null.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from shared_models.common import Schema, unit

Finite = Annotated[float, Field(allow_inf_nan=False)]
Complex = list[float]  # [re, im]


class LinearizationRequest(Schema):
    vessel: str
    speed_m_s: float | None = Field(
        None,
        gt=0.0,
        le=50.0,
        allow_inf_nan=False,
        description="Straight running at this speed (null: nominal); the thrust holds it.",
        json_schema_extra=unit("m/s"),
    )
    parameters: dict[str, Finite] = Field(default_factory=dict)
    parameter_scale: dict[str, Finite] = Field(default_factory=dict)
    method: Literal["numeric", "analytic"] = Field(
        "numeric", description="numeric: Jacobian of the full nonlinear model; analytic: P&B eqs. (50)-(56)."
    )
    n_frequencies: int = Field(200, ge=10, le=2000, description="Points of the Bode data, 1e-3 to 10 rad/s.")


class RollMode(Schema):
    eigenvalue: Complex
    natural_frequency_rad_s: float = Field(description="|lambda| of the roll pair (undamped).")
    damping_ratio: float
    period_s: float = Field(description="2 pi / |lambda|.")
    period_formula_s: float | None = Field(
        description="T0 = 2 pi sqrt((I_xx - K_pdot)/(rho g nabla GM)), P&B 8.1."
    )


class TransferFunctionOut(Schema):
    num: list[float] = Field(description="Numerator, descending powers of s.")
    den: list[float]
    zeros: list[Complex]
    poles: list[Complex]
    gain: float = Field(description="k in k prod(s - z) / prod(s - p).")
    non_minimum_phase: bool = Field(description="A zero in the right half-plane.")


class TransferFunctions(Schema):
    roll: TransferFunctionOut
    yaw_rate: TransferFunctionOut
    heading: TransferFunctionOut
    sway: TransferFunctionOut


class NomotoOut(Schema):
    K_1_s: float = Field(description="Gain of r/delta (1/s).")
    T1_s: float
    T2_s: float
    T3_s: float
    T_s: float = Field(description="T = T1 + T2 - T3 (Fossen 7.48).")


class Subsystem(Schema):
    states: list[str]
    A: list[list[float]]
    B: list[float]
    eigenvalues: list[Complex]


class Decoupled(Schema):
    roll: Subsystem = Field(description="Fossen (7.145): [p, phi].")
    sway_yaw: Subsystem = Field(description="Fossen (7.146): [v, r, psi].")


class Bode(Schema):
    magnitude_db: list[float]
    phase_deg: list[float]


class FrequencyResponse(Schema):
    omega_rad_s: list[float]
    roll: Bode
    yaw_rate: Bode
    heading: Bode
    sway: Bode


class Comparison(Schema):
    """The other method's matrices and the difference (this minus other)."""

    other_method: Literal["numeric", "analytic"]
    A: list[list[float]]
    B: list[list[float]]
    A_difference: list[list[float]]
    B_difference: list[list[float]]
    max_relative_difference: float = Field(description="max |this - other| / max |other| over A and B.")


class LinearizationResponse(Schema):
    vessel: str
    speed_m_s: float = Field(json_schema_extra=unit("m/s"))
    method: Literal["numeric", "analytic"]
    states: list[str]
    inputs: list[str]
    units: str
    A: list[list[float]]
    B: list[list[float]]
    eigenvalues: list[Complex]
    roll_mode: RollMode | None
    transfer_functions: TransferFunctions
    nomoto: NomotoOut | None
    pivot_point_m: float | None = Field(description="Fossen (7.65), > 0 forward of the body origin.")
    pivot_point_decoupled_m: float | None = Field(description="-K_v/K of the decoupled (7.146) subsystem.")
    pivot_point_coupled_m: float | None = Field(description="-v/r of the full linear model's steady turn.")
    decoupled: Decoupled
    comparison: Comparison | None
    frequency_response: FrequencyResponse
    compute_ms: float
