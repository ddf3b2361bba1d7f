"""POST /identifications: a ship's coefficients estimated from trial records (output-error least squares),
with intervals, correlations, the fit per record and channel, the held-out records predicted, and the
identified ship stored (docs/identification.md)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from shared_models.common import MAX_NAME_LENGTH, Finite, ParameterName, Schema, VesselId, unit

MAX_RECORDS = 8
MAX_PARAMETERS = 12
MAX_STARTS = 8
MAX_RECORD_SAMPLES = 200_000
MAX_CSV_CHARS = 4_000_000

Column = list[float] | None


def _column(description: str, u: str) -> Column:
    return Field(None, max_length=MAX_RECORD_SAMPLES, description=description, json_schema_extra=unit(u))


class RecordSpec(Schema):
    """A trial record: arrays (one value per time) or `csv` text with the same column names (the service's
    own CSV export, `POST /simulations?format=csv`, as it is)."""

    label: str = Field("", max_length=MAX_NAME_LENGTH, description="A name for the answer.")
    csv: str | None = Field(
        None,
        max_length=MAX_CSV_CHARS,
        description="CSV text: a header row of column names (those below), one row per sample.",
    )
    time_s: Column = _column("Times, strictly increasing.", "s")
    rudder_deg: Column = _column("The measured rudder angle (> 0 to port): it drives the model.", "deg")
    heading_deg: Column = _column("Heading (a heading or a yaw rate is required).", "deg")
    yaw_rate_deg_s: Column = _column("Yaw rate.", "deg/s")
    heel_deg: Column = _column("Heel (roll angle).", "deg")
    roll_rate_deg_s: Column = _column("Roll rate.", "deg/s")
    speed_m_s: Column = _column("Speed through the water.", "m/s")
    surge_m_s: Column = _column("Surge velocity.", "m/s")
    sway_m_s: Column = _column("Sway velocity.", "m/s")
    north_m: Column = _column("Position north.", "m")
    east_m: Column = _column("Position east.", "m")
    shaft_speed_rpm: Column = _column("Propeller shaft speed.", "rpm")
    n_P: Column = _column("Propeller shaft speed (the MMG tables' name).", "rev/s")
    rudder_command_deg: Column = _column("Accepted (the service's CSV has it), not fitted.", "deg")
    heading_command_deg: Column = _column("Accepted, not fitted.", "deg")
    wave_elevation_m: Column = _column("Accepted, not fitted.", "m")
    noise: dict[str, float] = Field(
        default_factory=dict,
        max_length=16,
        description="One standard deviation of a channel's measurement noise, in its unit "
        '({"heading_deg": 0.1}); a channel not named has its noise estimated from the record.',
    )

    @model_validator(mode="after")
    def _csv_or_arrays(self) -> RecordSpec:
        arrays = [n for n in self.columns() if getattr(self, n) is not None]
        if self.csv is not None and arrays:
            raise ValueError(f"give csv or arrays, not both (csv and {', '.join(arrays)})")
        if self.csv is None and not arrays:
            raise ValueError("a record needs csv text or arrays (time_s, rudder_deg, heading_deg...)")
        return self

    @classmethod
    def columns(cls) -> list[str]:
        return [n for n in cls.model_fields if n not in ("label", "csv", "noise")]


class IdentificationRequest(Schema):
    vessel: VesselId = Field(description="The base vessel (built-in or stored): the first guess.")
    parameters: list[ParameterName] | None = Field(
        None,
        max_length=MAX_PARAMETERS,
        description="The parameters to estimate (factors on the base's values). null: the most influential "
        "ones for these records by the sensitivity study's measure (the answer's `selection` says why).",
    )
    initial_speed_m_s: float | None = Field(
        None,
        gt=0.0,
        allow_inf_nan=False,
        description="The approach speed when a record has no speed or surge column (default: the "
        "vessel's nominal speed).",
        json_schema_extra=unit("m/s"),
    )
    records: list[RecordSpec] = Field(min_length=1, max_length=MAX_RECORDS, description="Fitted records.")
    validation: list[RecordSpec] = Field(
        default_factory=list, max_length=MAX_RECORDS, description="Held-out records, predicted only."
    )
    save_as: str | None = Field(
        None, min_length=1, max_length=MAX_NAME_LENGTH, description="The identified ship's name."
    )
    bounds: dict[ParameterName, list[Finite]] = Field(
        default_factory=dict,
        max_length=MAX_PARAMETERS,
        description="Tighter bounds on some estimates: parameter -> [lo, hi], factors on the base's value "
        "(each inside the factors its admissible range allows; 422 beyond). Without: the admissible "
        "range's, which is often open (any finite cubic coefficient).",
        examples=[{"N_rrr": [0.5, 2.0]}],
    )
    rudder_bias: bool = Field(
        False,
        description="Estimate each fitted record's rudder bias too: the model is driven by the recorded "
        "rudder less a constant angle, one unknown per record (a ship that needs some rudder to go "
        "straight, from its propeller's side force or an offset rudder sensor, is modelled by one that "
        "does not). The held-out records are driven by their rudder less the fitted records' mean bias.",
    )
    starts: int = Field(1, ge=1, le=MAX_STARTS, description="Fits from this many starting points.")
    seed: int = Field(0, ge=0, le=2**63 - 1, description="The random starting points' seed.")
    mode: Literal["auto", "sync", "job"] = Field(
        "auto",
        description="auto: answered at once when small, else a job (202); sync: at once (422 when too "
        "large); job: always a job.",
    )


class EstimateOut(Schema):
    value: float = Field(description="The estimate, in the parameter's unit.")
    published: float = Field(description="The base vessel's value.")
    scale: float = Field(description="value / published.")
    std_error: float = Field(description="Standard error of the value (from the Jacobian at the solution).")
    ci95: list[float] = Field(description="95 % interval of the value [lo, hi].")
    ci95_scale: list[float] = Field(description="The same as factors on the published value.")
    unit: str
    at_bound: bool = Field(description="The estimate ended at a bound of its admissible range.")


class Correlation(Schema):
    parameters: list[str]
    matrix: list[list[float]]


class ChannelErrors(Schema):
    label: str
    rms: dict[str, float] = Field(description="Per channel: RMS of model - record (the channel's unit).")
    max: dict[str, float] = Field(description="Per channel: largest |model - record|.")


class RecordFit(ChannelErrors):
    sha256: str = Field(description="SHA-256 of the record's values as fitted.")
    noise: dict[str, float] = Field(description="The noise level each channel was weighted by (last fit).")
    time_s: list[float]
    model: dict[str, list[float]] = Field(description="The identified model's channels at the times.")
    rudder_bias_deg: float | None = Field(
        None, description="The record's estimated rudder bias (`rudder_bias`; null when not asked for)."
    )
    rudder_bias_std_error_deg: float | None = Field(None, description="Its standard error.")


class Fit(Schema):
    records: list[RecordFit]


class ManoeuvreMetrics(Schema):
    kind: Literal["zigzag", "turning_circle"]
    overshoots_deg: list[float] = Field(default_factory=list)
    advance_m: float | None = None
    tactical_diameter_m: float | None = None


class ValidationRecord(ChannelErrors):
    base_rms: dict[str, float] = Field(description="The same errors of the base vessel (its values).")
    base_max: dict[str, float]
    kind: Literal["zigzag", "turning_circle"] | None = Field(
        description="The manoeuvre the record is, when it is one (from its rudder and heading)."
    )
    metrics: dict[str, ManoeuvreMetrics | None] = Field(
        description="record, identified, base: the manoeuvre's metrics of each."
    )
    time_s: list[float]
    model: dict[str, list[float]] = Field(description="The identified model's prediction.")
    rudder_bias_deg: float = Field(
        0.0,
        description="Both models were driven by the record's rudder less this (the fitted records' mean "
        "bias with `rudder_bias`, else 0).",
    )


class Validation(Schema):
    records: list[ValidationRecord]


class RankedParameter(Schema):
    parameter: str
    J_steering: float | None = Field(description="P&B eq. (58), percent, the largest over the records.")
    J_roll: float | None = Field(description="P&B eq. (57), percent.")
    verdict: str


class Selection(Schema):
    parameters: list[str]
    measure: str
    ranking: list[RankedParameter]


class IdentificationResponse(Schema):
    vessel: str = Field(description="The base vessel.")
    estimates: dict[str, EstimateOut]
    correlation: Correlation
    warnings: list[str]
    fit: Fit
    validation: Validation
    selection: Selection | None = Field(description="Why these parameters (parameters null), else null.")
    vessel_id: str | None = Field(
        description="The identified ship, stored (base + estimates): usable wherever a vessel id is. Null "
        "when it could not be stored (a warning says why)."
    )
    vessel_delete_token: str | None = Field(
        default=None,
        repr=False,
        description="DELETE /vessels/{vessel_id} needs it (answered at once: here, once; a job's ship takes "
        "the job's cancel_token).",
    )
    status: str = Field(description="converged, max_iterations or stopped (a model refused on the way).")
    message: str
    iterations: int = Field(description="Residual evaluations of least_squares, every fit together.")
    jacobians: int
    runs: int = Field(description="Model runs integrated.")
    residual_variance: float = Field(description="sum r^2 / (N - q) of the weighted residuals (about 1).")
    degrees_of_freedom: int
    records_sha256: str
    method: str
    compute_ms: float
    engine: Literal["local", "dask"] = Field(
        "local",
        description="Where the starts were fitted: this process, or the Dask cluster the service "
        "is configured with (RUDDERLAB_DASK_SCHEDULER; several starts only). The numbers are the same.",
    )
    workers: int | None = Field(None, description="The Dask cluster's workers then (null: local).")


class IdentificationJob(Schema):
    job_id: str
    status: Literal["queued", "running", "done", "cancelled", "failed", "interrupted"]
    progress: float = Field(ge=0.0, le=1.0)
    message: str | None = None
    result: IdentificationResponse | None = Field(None, description="The answer, once done.")
    cancel_token: str | None = Field(
        default=None,
        repr=False,
        description="Only in the 202 answer: DELETE /identifications/{job_id} needs 'Authorization: Bearer "
        "<cancel_token>' (or the admin token), and so does DELETE /vessels/{vessel_id} of its ship.",
    )
