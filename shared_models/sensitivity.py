"""Parameter-sensitivity studies (P&B section 8.2): request, per-run rows, the Tables 1-2 summary, jobs."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from shared_models.common import MIN_SPEED_NOTE, ParameterName, Schema, VesselId, unit
from shared_models.environment import EnvironmentSpec

DEFAULT_CHANGES_PERCENT = (-50.0, -10.0, 10.0, 50.0)
MAX_STUDY_DURATION_S = 3600.0
MAX_CHANGES = 100
MAX_PARAMETERS = 500

TestName = Literal["step", "chirp", "course_change"]
DEFAULT_TESTS: tuple[TestName, ...] = ("step", "chirp")
Change = Annotated[
    float,
    Field(gt=-100.0, le=1000.0, allow_inf_nan=False, json_schema_extra=unit("%")),
]


class SensitivityRequest(Schema):
    """Every listed parameter changed alone by every listed percentage, under every listed test."""

    vessel: VesselId
    parameters: list[ParameterName] | None = Field(
        None,
        min_length=1,
        max_length=MAX_PARAMETERS,
        description="Parameter names to change, each alone (any name of GET /vessels/{id}; unique). "
        "null: every non-zero hydrodynamic coefficient of the sway, roll and yaw equations (the 27 rows "
        "of P&B Tables 1-2 for the naval vessel); see GET /sensitivity/options/{vessel}.",
    )
    changes_percent: list[Change] = Field(
        default_factory=lambda: list(DEFAULT_CHANGES_PERCENT),
        min_length=1,
        max_length=MAX_CHANGES,
        description="Changes of each parameter, in percent of its value (> -100, <= 1000, unique): the "
        "parameter is multiplied by 1 + change / 100.",
        json_schema_extra=unit("%"),
    )
    tests: list[TestName] = Field(
        default_factory=lambda: list(DEFAULT_TESTS),
        min_length=1,
        max_length=3,
        description="Rudder tests (unique): step = P&B test 1, a 10 deg step towards port; chirp = P&B "
        "test 2, a 5 deg sine whose period goes linearly from 10 s to 6 s over the run; course_change = a "
        "closed-loop test, a 20 deg course change to starboard under the autopilot designed on the nominal "
        "model.",
    )
    speed_m_s: float | None = Field(
        None,
        gt=0.0,
        le=50.0,
        allow_inf_nan=False,
        description="Approach speed of every run (null: the vessel's nominal speed)." + MIN_SPEED_NOTE,
        json_schema_extra=unit("m/s"),
    )
    duration_s: float = Field(
        150.0,
        gt=0.0,
        le=MAX_STUDY_DURATION_S,
        allow_inf_nan=False,
        description="Length of each run (P&B: 150 s); the chirp sweeps its period over the whole run.",
        json_schema_extra=unit("s"),
    )
    sample_time_s: float = Field(
        0.1,
        ge=0.01,
        le=60.0,
        allow_inf_nan=False,
        description="Sampling of the sums of eqs. (57)-(58); at most duration_s.",
        json_schema_extra=unit("s"),
    )
    environment: EnvironmentSpec | None = Field(
        None,
        description="Current, wind and waves of every run (the nominal one's too); null: calm water.",
    )
    rank_by: Literal["max", "roll", "steering"] = Field(
        "max",
        description="Ranking of the summary: the largest of J_roll and J_steering over the changes (max), "
        "or J_roll or J_steering alone.",
    )
    mode: Literal["auto", "job"] = Field(
        "auto",
        description="auto: answer at once (200) unless the study is large (then 202 with a job); job: "
        "always run as a job with progress (202).",
    )


class SensitivityTest(Schema):
    name: TestName = Field(description="Test name as in the request.")
    description: str = Field(description="The rudder command of the test.")


class SensitivityBaseline(Schema):
    """The nominal run of one test, the reference of every J of that test."""

    test: TestName = Field(description="Test name.")
    status: Literal["ok", "diverged"] = Field(description="diverged: the nominal run stopped early.")
    message: str | None = Field(None, description="Why and when the nominal run diverged (null when ok).")
    roll_sum: float | None = Field(
        None,
        description="Sum over the samples of p^2 + phi^2 (SI: rad^2/s^2 + rad^2), the reference of eq. "
        "(57); null without roll or when diverged.",
        json_schema_extra=unit("rad^2/s^2 + rad^2"),
    )
    steering_sum: float | None = Field(
        None,
        description="Sum over the samples of v^2 + r^2 (SI: m^2/s^2 + rad^2/s^2), the reference of eq. "
        "(58); null when diverged.",
        json_schema_extra=unit("m^2/s^2 + rad^2/s^2"),
    )


class SensitivityRow(Schema):
    """One run: a parameter changed alone under one test, compared with that test's nominal run."""

    parameter: str = Field(description="Parameter name.")
    test: TestName = Field(description="Test name.")
    change_percent: float = Field(description="Change of the parameter.", json_schema_extra=unit("%"))
    J_roll_percent: float | None = Field(
        description="J_roll of eq. (57): |100 (sum p~^2 + phi~^2 - sum p^2 + phi^2) / sum p^2 + phi^2| "
        "(null: diverged, or no roll).",
        json_schema_extra=unit("%"),
    )
    J_steering_percent: float | None = Field(
        description="J_steering of eq. (58): the same with v and r in SI (null: diverged).",
        json_schema_extra=unit("%"),
    )
    roll_change_percent: float | None = Field(
        description="J_roll without the modulus: > 0 when the changed parameter gives more roll energy.",
        json_schema_extra=unit("%"),
    )
    steering_change_percent: float | None = Field(
        description="J_steering without the modulus: > 0 when it gives more sway/yaw energy.",
        json_schema_extra=unit("%"),
    )
    status: Literal["ok", "diverged", "baseline_diverged"] = Field(
        description="diverged: this run stopped early (capsize, loss of speed, non-finite state); "
        "baseline_diverged: the test's nominal run did. J is null in both cases."
    )
    message: str | None = Field(None, description="Why and when the run diverged (null when ok).")


class SensitivityColumn(Schema):
    """One |change| m of the Tables 1-2 layout, both signs and the larger of the two."""

    change_percent: float = Field(
        description="The magnitude m of the change: the column of -m and +m.", json_schema_extra=unit("%")
    )
    J_roll_percent: float | None = Field(
        description="The larger J_roll of -m and +m (Tables 1-2's ±m column).", json_schema_extra=unit("%")
    )
    J_roll_minus_percent: float | None = Field(
        description="J_roll at -m (null: not requested, or diverged).", json_schema_extra=unit("%")
    )
    J_roll_plus_percent: float | None = Field(
        description="J_roll at +m (null: not requested, or diverged).", json_schema_extra=unit("%")
    )
    J_steering_percent: float | None = Field(
        description="The larger J_steering of -m and +m.", json_schema_extra=unit("%")
    )
    J_steering_minus_percent: float | None = Field(
        description="J_steering at -m.", json_schema_extra=unit("%")
    )
    J_steering_plus_percent: float | None = Field(
        description="J_steering at +m.", json_schema_extra=unit("%")
    )


class SensitivitySummaryRow(Schema):
    """A parameter under a test, in the layout of P&B Tables 1-2, ranked within the test."""

    rank: int = Field(description="1 = most influential within the test.")
    test: TestName = Field(description="Test name.")
    parameter: str = Field(description="Parameter name.")
    symbol: str = Field(description="The parameter's symbol as in the source.")
    influence_percent: float | None = Field(
        description="The ranking measure (see rank_by); null if a change made the model diverge (ranked "
        "first).",
        json_schema_extra=unit("%"),
    )
    diverged: bool = Field(description="True if any change of this parameter made the run diverge.")
    columns: list[SensitivityColumn] = Field(description="One column per |change|, the largest first.")


class SensitivityResponse(Schema):
    vessel: str = Field(description="Vessel id.")
    speed_m_s: float = Field(description="Approach speed of every run.", json_schema_extra=unit("m/s"))
    duration_s: float = Field(description="Length of each run.", json_schema_extra=unit("s"))
    sample_time_s: float = Field(description="Sampling of the sums.", json_schema_extra=unit("s"))
    parameters: list[str] = Field(description="Parameters changed, in request (or table) order.")
    changes_percent: list[float] = Field(description="Changes, as requested.", json_schema_extra=unit("%"))
    tests: list[SensitivityTest] = Field(description="The tests, as requested.")
    rank_by: Literal["max", "roll", "steering"] = Field(description="Ranking measure of the summary.")
    runs: int = Field(description="Runs of the study: tests x (1 nominal + parameters x changes).")
    baselines: list[SensitivityBaseline] = Field(description="The nominal run of each test.")
    rows: list[SensitivityRow] = Field(
        description="One row per test, parameter and change, in that order (tests, then parameters, then "
        "changes, as listed)."
    )
    summary: list[SensitivitySummaryRow] = Field(
        description="Tables 1-2 layout: per test, one row per parameter, sorted by influence."
    )
    compute_ms: float = Field(
        description="Wall-clock time of the computation on the server.", json_schema_extra=unit("ms")
    )


class SensitivityJob(SensitivityResponse):
    """A study run in the background: the response so far plus its progress. Poll it with GET, stop it
    with DELETE, from any server process on the same database. A finished job is kept for `expires_in_s`
    (a week), also across restarts, then forgotten (404)."""

    job_id: str = Field(description="Job id for GET/DELETE /api/v1/sensitivity/{job_id}.")
    status: Literal["queued", "running", "done", "cancelled", "failed", "interrupted"] = Field(
        description="queued (waiting for the job before it), running, done, cancelled (by DELETE; the "
        "rows computed before are kept), failed (see message) or interrupted (the server process running "
        "it stopped; the rows computed before are kept; post the study again to run it)."
    )
    progress: float = Field(ge=0.0, le=1.0, description="Fraction of the runs integrated (runs_done / runs).")
    runs_done: int = Field(description="Runs integrated so far, nominal runs included.")
    rows_offset: int = Field(
        description="Index of the first row returned (the `rows_from` query parameter): rows[i] is row "
        "rows_offset + i of the study."
    )
    rows_total: int = Field(description="Rows computed so far (all of them, whatever rows_from).")
    message: str | None = Field(None, description="Why the job failed (null otherwise).")
    expires_in_s: float | None = Field(
        None,
        description="Seconds until a finished job is forgotten (null while queued or running).",
        json_schema_extra=unit("s"),
    )
    cancel_token: str | None = Field(
        default=None,
        repr=False,  # a secret: never in a log line or a traceback
        description="Only in the 202 answer that created the job, once: DELETE /sensitivity/{job_id} needs "
        "'Authorization: Bearer <cancel_token>' (or the admin token). Null in every later answer.",
    )


class SensitivityLimits(Schema):
    max_runs: int = Field(description="Most runs one study may have.")
    max_steps: int = Field(description="Most RK4 steps one study may take (runs x duration / step).")
    sync_max_runs: int = Field(description="Larger studies are answered with a job (202).")
    sync_max_steps: int = Field(description="Studies with more RK4 steps are answered with a job (202).")
    max_pending_jobs: int = Field(description="Jobs queued or running at once; more are refused (429).")


class SensitivityOptions(Schema):
    """What a client needs to build a sensitivity request for one vessel."""

    vessel: str = Field(description="Vessel id.")
    default_parameters: list[str] = Field(
        description="The parameters studied when `parameters` is null, in table order."
    )
    parameters: list[str] = Field(description="Every name `parameters` may contain.")
    default_changes_percent: list[float] = Field(
        description="The default changes.", json_schema_extra=unit("%")
    )
    tests: list[SensitivityTest] = Field(description="The available tests.")
    limits: SensitivityLimits = Field(description="Size limits of a study and of the synchronous answer.")
