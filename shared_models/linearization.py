"""POST /linearizations: the linear lateral (sway-roll-yaw) model about straight running and its analysis.

Matrices, poles and zeros are SI with radians (control convention), as ``units`` says; complex numbers
are ``[re, im]`` pairs. The states are the vessel's own (``states``): [v, p, r, phi, psi] for a 4-DOF ship,
[v, r, psi] for a 3-DOF one, [r, psi] or [r, q, psi] for a Nomoto model. A quantity undefined for the given
parameters (a singular steady state, complex sway-yaw poles for Nomoto, GM <= 0 for T0), or one the model
has no state for (roll of a 3-DOF ship, sway of a Nomoto model), is null: absent, never zero-filled.
"""

from __future__ import annotations

from typing import Literal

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

Complex = list[float]  # [re, im]


class LinearizationRequest(Schema):
    vessel: VesselId
    speed_m_s: float | None = Field(
        None,
        gt=0.0,
        le=50.0,
        allow_inf_nan=False,
        description="Straight running at this speed (null: nominal); the thrust holds it." + MIN_SPEED_NOTE,
        json_schema_extra=unit("m/s"),
    )
    parameters: dict[ParameterName, Finite] = overrides_field(
        "Absolute parameter overrides by name, each in its unit (see GET /api/v1/vessels/{id})."
    )
    parameter_scale: dict[ParameterName, Finite] = overrides_field(
        "Multipliers by parameter name, applied after `parameters`."
    )
    method: Literal["numeric", "analytic"] = Field(
        "numeric",
        description="numeric: Jacobian of the full nonlinear model; analytic: the source's own linear model "
        "(P&B eqs. (50)-(56); Son & Nomoto's published matrices; Mariner's linear coefficients; Table 7.1's "
        "Nomoto transfer functions).",
    )
    n_frequencies: int = Field(200, ge=10, le=2000, description="Points of the Bode data, 1e-3 to 10 rad/s.")


class RollMode(Schema):
    eigenvalue: Complex = Field(
        description="[re, im], im > 0: the oscillatory mode of the [v, p, r, phi] block with the largest "
        "roll-angle participation.",
        json_schema_extra=unit("1/s"),
    )
    natural_frequency_rad_s: float = Field(
        description="|lambda| of the roll pair (undamped).", json_schema_extra=unit("rad/s")
    )
    damping_ratio: float = Field(description="Relative damping -Re(lambda) / |lambda| (dimensionless).")
    period_s: float = Field(description="2 pi / |lambda|.", json_schema_extra=unit("s"))
    period_formula_s: float | None = Field(
        description="T0 = 2 pi sqrt((I_xx - K_pdot)/(rho g nabla GM)), P&B 8.1.", json_schema_extra=unit("s")
    )


class TransferFunctionOut(Schema):
    num: list[float] = Field(description="Numerator, descending powers of s.")
    den: list[float] = Field(description="Denominator, descending powers of s (monic).")
    zeros: list[Complex] = Field(
        description="Invariant zeros as [re, im] pairs, sorted.", json_schema_extra=unit("1/s")
    )
    poles: list[Complex] = Field(
        description="Poles as [re, im] pairs, sorted (heading: with the integrator at 0).",
        json_schema_extra=unit("1/s"),
    )
    gain: float = Field(description="k in k prod(s - z) / prod(s - p).")
    non_minimum_phase: bool = Field(description="A zero in the right half-plane.")


_NO_ROLL = " Null: the model has no roll degree of freedom (3-DOF ship, Nomoto model)."
_NO_SWAY = " Null: the model has no sway degree of freedom (Nomoto model)."


class TransferFunctions(Schema):
    roll: TransferFunctionOut | None = Field(None, description="phi / delta (rad/rad)." + _NO_ROLL)
    yaw_rate: TransferFunctionOut = Field(description="r / delta ((rad/s)/rad).")
    heading: TransferFunctionOut = Field(description="psi / delta = (r / delta) / s (rad/rad).")
    sway: TransferFunctionOut | None = Field(None, description="v / delta ((m/s)/rad)." + _NO_SWAY)


class NomotoOut(Schema):
    order: Literal[1, 2] = Field(
        2,
        description="2: r/delta = K (1 + T3 s) / ((1 + T1 s)(1 + T2 s)) (Fossen 7.46); 1: r/delta = "
        "K / (1 + T s) (7.49), a model with a one-state yaw subsystem (first-order Nomoto model).",
    )
    K_1_s: float = Field(description="Gain of r/delta (1/s).", json_schema_extra=unit("1/s"))
    T1_s: float = Field(
        description="Larger pole time constant (by value) of r/delta = K (1 + T3 s) / ((1 + T1 s)(1 + T2 s)) "
        "(Fossen 7.46), from the sway-yaw [v, r] subsystem (a Nomoto model: its own [r, q]); order 1: T.",
        json_schema_extra=unit("s"),
    )
    T2_s: float | None = Field(
        None,
        description="Smaller pole time constant of (7.46). Null for a first-order model, which has none.",
        json_schema_extra=unit("s"),
    )
    T3_s: float | None = Field(
        None,
        description="Zero time constant of (7.46). Null for a first-order model, which has none.",
        json_schema_extra=unit("s"),
    )
    T_s: float = Field(description="T = T1 + T2 - T3 (Fossen 7.48).", json_schema_extra=unit("s"))


class Subsystem(Schema):
    states: list[str] = Field(description="State names, the row and column order of A and B.")
    A: list[list[float]] = Field(description="State matrix, rows and columns in `states` order (SI, rad).")
    B: list[float] = Field(description="Rudder input column, one entry per state (SI, rad).")
    eigenvalues: list[Complex] = Field(
        description="Eigenvalues of A as [re, im] pairs.", json_schema_extra=unit("1/s")
    )


class Decoupled(Schema):
    roll: Subsystem | None = Field(None, description="Fossen (7.145): [p, phi]." + _NO_ROLL)
    sway_yaw: Subsystem = Field(
        description="Fossen (7.146): [v, r, psi] (a Nomoto model: its yaw states, [r, psi] or [r, q, psi])."
    )


class Bode(Schema):
    magnitude_db: list[float] = Field(
        description="20 log10 |H(j omega)|, one value per frequency.", json_schema_extra=unit("dB")
    )
    phase_deg: list[float] = Field(
        description="Unwrapped phase of H(j omega), one value per frequency.", json_schema_extra=unit("deg")
    )


class FrequencyResponse(Schema):
    omega_rad_s: list[float] = Field(
        description="Frequencies, log-spaced from 1e-3 to 10 rad/s (n_frequencies points).",
        json_schema_extra=unit("rad/s"),
    )
    roll: Bode | None = Field(None, description="phi / delta." + _NO_ROLL)
    yaw_rate: Bode = Field(description="r / delta.")
    heading: Bode = Field(description="psi / delta (with the integrator).")
    sway: Bode | None = Field(None, description="v / delta." + _NO_SWAY)


class Comparison(Schema):
    """The other method's matrices and the difference (this minus other)."""

    other_method: Literal["numeric", "analytic"] = Field(description="The method compared with.")
    A: list[list[float]] = Field(description="The other method's A (n x n, SI, rad).")
    B: list[list[float]] = Field(description="The other method's B (n x 1, SI, rad).")
    A_difference: list[list[float]] = Field(description="This method's A minus the other's.")
    B_difference: list[list[float]] = Field(description="This method's B minus the other's.")
    max_relative_difference: float = Field(description="max |this - other| / max |other| over A and B.")
    explanation: str | None = Field(
        None,
        description="Why the two differ, for this vessel (null: they agree to round-off, or no reason is "
        "known).",
    )


class AutopilotLoop(Schema):
    """The default autopilot's loop on this linear model, broken at the rudder command (docs/autopilot.md):
    L = servo (C_psi G_psi + C_p G_p), S = 1 / (1 + L), on the frequencies of `frequency_response`."""

    natural_frequency_rad_s: float = Field(
        description="The designed heading loop natural frequency.", json_schema_extra=unit("rad/s")
    )
    kp: float = Field(description="Proportional gain (rad/rad).")
    kd: float = Field(description="Derivative gain.", json_schema_extra=unit("s"))
    ki: float = Field(description="Integral gain.", json_schema_extra=unit("1/s"))
    roll_gain_s: float = Field(
        description="Rudder-roll damping gain (0: the heading loop alone).", json_schema_extra=unit("s")
    )
    closed_loop_stable: bool = Field(description="Whether the closed linear loop is stable.")
    gain_margin_db: float | None = Field(
        None, description="Signed gain margin (null: no phase crossover).", json_schema_extra=unit("dB")
    )
    phase_margin_deg: float | None = Field(
        None, description="Signed phase margin (null: no gain crossover).", json_schema_extra=unit("deg")
    )
    sensitivity_peak_db: float = Field(description="Peak of |S|.", json_schema_extra=unit("dB"))
    sensitivity_above_one_rad_s: list[float] | None = Field(
        None, description="[low, high] around the peak where |S| > 1.", json_schema_extra=unit("rad/s")
    )
    loop_magnitude_db: list[float] = Field(description="|L(jw)|.", json_schema_extra=unit("dB"))
    loop_phase_deg: list[float] = Field(description="arg L(jw), unwrapped.", json_schema_extra=unit("deg"))
    sensitivity_db: list[float] = Field(description="|S(jw)|.", json_schema_extra=unit("dB"))
    roll_ratio_db: list[float] | None = Field(
        None,
        description="|roll with / roll without the loop| for a roll moment (null: no roll DOF); below 0 dB "
        "the loop reduces roll, above it amplifies it (the waterbed).",
        json_schema_extra=unit("dB"),
    )


class LinearizationResponse(Schema):
    vessel: str = Field(description="Vessel id.")
    speed_m_s: float = Field(
        description="Speed of the straight running linearised about.", json_schema_extra=unit("m/s")
    )
    method: Literal["numeric", "analytic"] = Field(description="Method of A and B (as requested).")
    states: list[str] = Field(
        description="State names, the row order of A and B: z = [v, p, r, phi, psi] for a 4-DOF ship, "
        "[v, r, psi] for a 3-DOF one, [r, psi] (first order) or [r, q, psi] (second order; q = r_dot - "
        "K T3 delta / (T1 T2)) for a Nomoto model."
    )
    inputs: list[str] = Field(
        description="Input names (['delta'], the actual rudder angle), the columns of B."
    )
    units: str = Field(description="Unit system of the matrices, poles and zeros ('SI, rad').")
    A: list[list[float]] = Field(description="State matrix (n x n) of z_dot = A z + B delta.")
    B: list[list[float]] = Field(description="Input matrix (n x 1); delta > 0 turns to port.")
    eigenvalues: list[Complex] = Field(
        description="Eigenvalues of A without the psi row and column (e.g. the [v, p, r, phi] block) as "
        "[re, im] pairs (psi's integrator at 0 left out); a positive real part is a course-unstable mode.",
        json_schema_extra=unit("1/s"),
    )
    roll_mode: RollMode | None = Field(
        description="The roll mode (null: no oscillatory mode, or no roll degree of freedom)."
    )
    transfer_functions: TransferFunctions = Field(description="Transfer functions from delta to each output.")
    nomoto: NomotoOut | None = Field(
        description="Nomoto constants (null: complex sway-yaw poles, or a singular model whose constants are "
        "not finite)."
    )
    pivot_point_m: float | None = Field(
        description="Fossen (7.65), > 0 forward of the body origin (null: no sway state, as in a Nomoto "
        "model).",
        json_schema_extra=unit("m"),
    )
    pivot_point_decoupled_m: float | None = Field(
        description="-K_v/K of the decoupled (7.146) subsystem.", json_schema_extra=unit("m")
    )
    pivot_point_coupled_m: float | None = Field(
        description="-v/r of the full linear model's steady turn.", json_schema_extra=unit("m")
    )
    decoupled: Decoupled = Field(description="Fossen's decoupled roll and sway-yaw subsystems.")
    comparison: Comparison | None = Field(
        description="The other method's matrices (null: no analytic model for this vessel)."
    )
    frequency_response: FrequencyResponse = Field(description="Bode data of each transfer function.")
    autopilot: list[AutopilotLoop] | None = Field(
        None,
        description="The default autopilot's loop analysis: the heading loop alone, then (4-DOF ships) with "
        "rudder-roll damping (null: no Nomoto model).",
    )
    compute_ms: float = Field(
        description="Wall-clock time of the computation on the server.", json_schema_extra=unit("ms")
    )
