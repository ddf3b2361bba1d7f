"""POST /sensitivity, GET/DELETE /sensitivity/{job_id} and the options, against a real uvicorn process."""

from __future__ import annotations

import time
from collections.abc import Callable

import httpx
import pytest

from backend.ships import sensitivity
from backend.ships.vessels import get_vessel
from shared_models.sensitivity import SensitivityJob, SensitivityOptions, SensitivityResponse
from tests.api.test_bad_input import check as check_error  # the one error-body check of the API tests

SMALL = {"vessel": "naval_vessel", "parameters": ["N_|u|r", "K_p"], "changes_percent": [-50, 0, 50]}
EQ_59 = {"N_|u|v", "N_|u|r", "N_r|v|", "K_|u|v", "K_ur", "Y_|u|v", "Y_ur"}


def post(client: httpx.Client, body: object) -> httpx.Response:
    return client.post("/sensitivity", json=body)


POLL_S = 0.02  # a job's state is only seen by asking: the interval between two GETs, not a wait for time


def poll(
    client: httpx.Client, job_id: str, until: Callable[[SensitivityJob], bool], timeout: float = 120.0
) -> list[SensitivityJob]:
    """GET the job until ``until`` holds for it (or fail after ``timeout``); every answer, in order."""
    seen = []
    deadline = time.monotonic() + timeout
    while True:
        resp = client.get(f"/sensitivity/{job_id}")
        assert resp.status_code == 200, resp.text
        seen.append(SensitivityJob.model_validate(resp.json()))
        if until(seen[-1]):
            return seen
        assert time.monotonic() < deadline, seen[-1]
        time.sleep(POLL_S)


def wait(client: httpx.Client, job_id: str, timeout: float = 120.0) -> list[SensitivityJob]:
    """Poll until the job is finished; every answer, in order."""
    return poll(client, job_id, lambda j: j.status in ("done", "cancelled", "failed"), timeout)


def test_create_sensitivity_small_study_answers_at_once(client: httpx.Client) -> None:
    resp = post(client, SMALL)
    assert resp.status_code == 200, resp.text
    body = SensitivityResponse.model_validate(resp.json())
    assert body.vessel == "naval_vessel" and body.runs == 2 * (1 + 2 * 3) and len(body.rows) == 12
    assert (
        body.speed_m_s == 8.0
        and body.duration_s == 150.0
        and [t.name for t in body.tests] == ["step", "chirp"]
    )
    assert [(r.test, r.parameter, r.change_percent) for r in body.rows[:3]] == [
        ("step", "N_|u|r", -50.0),
        ("step", "N_|u|r", 0.0),
        ("step", "N_|u|r", 50.0),
    ]
    for r in body.rows:
        assert r.status == "ok"
        if r.change_percent == 0:
            assert r.J_roll_percent == 0.0 and r.J_steering_percent == 0.0
    # the same numbers as the physics core
    core = sensitivity.run_study(
        sensitivity.plan(get_vessel("naval_vessel"), SMALL["parameters"], SMALL["changes_percent"])  # type: ignore[arg-type]
    )
    for got, want in zip(body.rows, core.rows, strict=True):
        assert got.J_roll_percent == pytest.approx(want.J_roll, rel=1e-12)
        assert got.J_steering_percent == pytest.approx(want.J_steering, rel=1e-12)
        assert got.roll_change_percent == pytest.approx(want.roll_change, rel=1e-12)
    assert [b.test for b in body.baselines] == ["step", "chirp"]
    assert all(b.status == "ok" and b.roll_sum and b.steering_sum for b in body.baselines)
    # Tables 1-2 layout: per test, ranked, one column per |change| (50 then 0)
    assert [(s.test, s.rank) for s in body.summary] == [("step", 1), ("step", 2), ("chirp", 1), ("chirp", 2)]
    first = body.summary[0]
    assert first.parameter == "N_|u|r" and first.symbol == "N_{|u|r}"
    assert [c.change_percent for c in first.columns] == [50.0, 0.0]
    c50 = first.columns[0]
    assert c50.J_roll_percent == max(c50.J_roll_minus_percent or 0, c50.J_roll_plus_percent or 0)
    assert first.influence_percent == max(c50.J_roll_percent or 0, c50.J_steering_percent or 0)
    assert body.compute_ms > 0


def test_create_sensitivity_default_naval_study_ranks_eq_59_first(client: httpx.Client) -> None:
    resp = post(client, {"vessel": "naval_vessel"})
    assert resp.status_code == 200, resp.text
    body = SensitivityResponse.model_validate(resp.json())
    assert body.runs == 218 and len(body.parameters) == 27 and len(body.rows) == 216
    assert body.changes_percent == [-50.0, -10.0, 10.0, 50.0]
    step = [s for s in body.summary if s.test == "step"]
    assert {s.parameter for s in step[:7]} == EQ_59
    by_roll = SensitivityResponse.model_validate(
        post(client, {"vessel": "naval_vessel", "tests": ["chirp"], "rank_by": "roll"}).json()
    )
    roll = [s.columns[0].J_roll_percent or 0.0 for s in by_roll.summary]
    assert roll == sorted(roll, reverse=True) and by_roll.summary[0].parameter == "K_p"


def test_create_sensitivity_job_progress_partial_rows_and_result(client: httpx.Client) -> None:
    study = {"vessel": "naval_vessel", "mode": "job"}  # the default study as a job: 218 runs, 4 chunks
    resp = post(client, study)
    assert resp.status_code == 202, resp.text
    job = SensitivityJob.model_validate(resp.json())
    assert resp.headers["location"] == f"/api/v1/sensitivity/{job.job_id}"
    assert job.status in ("queued", "running") and job.runs == 218
    seen = [job, *wait(client, job.job_id)]
    final = seen[-1]
    assert final.status == "done" and final.progress == 1.0 and final.runs_done == 218
    assert final.rows_total == len(final.rows) == 216 and final.expires_in_s is not None
    progress = [s.progress for s in seen]
    totals = [s.rows_total for s in seen]
    assert progress == sorted(progress) and totals == sorted(totals)
    for s in seen:  # partial rows are a prefix of the final ones; the summary covers complete parameters
        assert [r.model_dump() for r in s.rows] == [r.model_dump() for r in final.rows[: len(s.rows)]]
        assert len(s.summary) <= len(s.rows)
    sync = SensitivityResponse.model_validate(post(client, {"vessel": "naval_vessel"}).json())
    assert [r.model_dump() for r in final.rows] == [r.model_dump() for r in sync.rows]
    assert [s.parameter for s in final.summary] == [s.parameter for s in sync.summary]
    tail = SensitivityJob.model_validate(client.get(f"/sensitivity/{job.job_id}?rows_from=200").json())
    assert tail.rows_offset == 200 and tail.rows_total == 216
    assert [r.model_dump() for r in tail.rows] == [r.model_dump() for r in final.rows[200:]]


def test_create_sensitivity_over_the_threshold_becomes_a_job(client: httpx.Client) -> None:
    changes = [c for c in range(-95, 95, 5)]  # 38 changes x 27 parameters x 2 tests + 2 = 2054 runs > 2000
    resp = post(client, {"vessel": "naval_vessel", "changes_percent": changes, "duration_s": 5})
    assert resp.status_code == 202, resp.text
    job = SensitivityJob.model_validate(resp.json())
    assert job.runs == 2054
    final = wait(client, job.job_id)[-1]
    assert final.status == "done" and len(final.rows) == 2052 and len(final.summary) == 54
    assert [c.change_percent for c in final.summary[0].columns][:2] == [95.0, 90.0]
    just_under = {"vessel": "naval_vessel", "changes_percent": changes[:37], "duration_s": 5}  # 2000 runs
    assert post(client, just_under).status_code == 200


def test_cancel_sensitivity_job_stops_it(client: httpx.Client) -> None:
    changes = [c for c in range(-99, 101, 2)]  # 100 changes: 5402 runs of 150 s, half a minute of work
    job = SensitivityJob.model_validate(
        post(client, {"vessel": "naval_vessel", "changes_percent": changes}).json()
    )
    poll(client, job.job_id, lambda j: j.runs_done > 0, timeout=60)
    assert job.cancel_token is not None
    owner = {"Authorization": f"Bearer {job.cancel_token}"}
    resp = client.delete(f"/sensitivity/{job.job_id}", headers=owner)
    assert resp.status_code == 200, resp.text
    cancelled = SensitivityJob.model_validate(resp.json())
    assert cancelled.status == "cancelled" and 0 < cancelled.runs_done < cancelled.runs == 5402
    assert cancelled.rows_total == len(cancelled.rows) > 0 and cancelled.progress < 1.0
    # the registry runs its jobs one after another on one worker: once a small job queued after the
    # cancel has finished, the cancelled one has certainly stopped working
    small = SensitivityJob.model_validate(post(client, {**SMALL, "mode": "job"}).json())
    assert wait(client, small.job_id)[-1].status == "done"
    later = SensitivityJob.model_validate(client.get(f"/sensitivity/{job.job_id}").json())
    assert later.status == "cancelled" and later.runs_done == cancelled.runs_done
    assert later.cancel_token is None  # given once, in the 202
    again = client.delete(f"/sensitivity/{job.job_id}", headers=owner)  # idempotent
    assert again.status_code == 200 and again.json()["status"] == "cancelled"


def test_create_sensitivity_too_many_pending_jobs_is_429(client: httpx.Client) -> None:
    changes = [c for c in range(-99, 101, 2)]
    big = {"vessel": "naval_vessel", "changes_percent": changes}
    ids = []
    try:
        for _ in range(4):
            resp = post(client, big)
            assert resp.status_code == 202, resp.text
            ids.append((resp.json()["job_id"], resp.json()["cancel_token"]))
        check_error(post(client, big), 429, "mode", "at most 4")
    finally:
        for job_id, token in reversed(ids):  # the queued first, so the running one is not followed by another
            owner = {"Authorization": f"Bearer {token}"}
            assert client.delete(f"/sensitivity/{job_id}", headers=owner).json()["status"] == "cancelled"
    assert post(client, {**big, "mode": "job", "changes_percent": [10]}).status_code == 202  # room again


def test_get_sensitivity_job_unknown_is_404(client: httpx.Client) -> None:
    check_error(client.get("/sensitivity/nope"), 404, "job_id", "no sensitivity job")
    check_error(client.delete("/sensitivity/nope"), 404, "job_id", "no sensitivity job")


def test_get_sensitivity_options(client: httpx.Client) -> None:
    resp = client.get("/sensitivity/options/naval_vessel")
    assert resp.status_code == 200, resp.text
    opts = SensitivityOptions.model_validate(resp.json())
    assert len(opts.default_parameters) == 27 and "N_|u|r" in opts.default_parameters
    assert "X_vr" in opts.parameters and "X_vr" not in opts.default_parameters
    assert [t.name for t in opts.tests] == [
        "step",
        "chirp",
        "course_change",
    ] and opts.default_changes_percent == [
        -50,
        -10,
        10,
        50,
    ]
    assert opts.limits.max_runs == 20_000 and opts.limits.sync_max_runs == 2000
    check_error(client.get("/sensitivity/options/titanic"), 404, "vessel", "naval_vessel")


@pytest.mark.parametrize(
    ("body", "status", "field", "words"),
    [
        ({"parameters": ["N_|u|r", "N_uuu"]}, 422, "parameters.1", "N_|u|v"),
        ({"parameters": []}, 422, "parameters", "at least 1"),
        ({"parameters": ["K_p", "K_p"]}, 422, "parameters.1", "twice"),
        ({"changes_percent": []}, 422, "changes_percent", "at least 1"),
        ({"changes_percent": [10, -100]}, 422, "changes_percent.1", "greater than -100"),
        ({"changes_percent": [10, 10]}, 422, "changes_percent.1", "twice"),
        ({"tests": ["zigzag"]}, 422, "tests.0", "step"),
        ({"tests": ["step", "step"]}, 422, "tests.1", "twice"),
        ({"duration_s": 3601}, 422, "duration_s", "3600"),
        ({"duration_s": 10, "sample_time_s": 20}, 422, "sample_time_s", "duration"),
        ({"speed_m_s": 0}, 422, "speed_m_s", "greater than 0"),
        ({"changes_percent": list(range(1, 100)), "parameters": None, "duration_s": 3000}, 422, "duration_s",
         "at most"),
        ({"vessel": "titanic"}, 404, "vessel", "naval_vessel"),
        ({"mode": "later"}, 422, "mode", "auto"),
        ({"bogus": 1}, 422, "bogus", "extra"),
    ],
)  # fmt: skip
def test_create_sensitivity_bad_input_names_the_field(
    client: httpx.Client, body: dict[str, object], status: int, field: str, words: str
) -> None:
    check_error(post(client, {"vessel": "naval_vessel", **body}), status, field, words)


def test_create_sensitivity_too_many_runs_is_422(client: httpx.Client) -> None:
    names = list(get_vessel("container_rpmm").table.names)  # > 100 names x 100 changes x 2 tests
    body = {"vessel": "container_rpmm", "parameters": names, "changes_percent": list(range(1, 101))}
    check_error(post(client, body), 422, "parameters", "at most 20000")


def test_create_sensitivity_non_finite_change_is_422(client: httpx.Client) -> None:
    raw = '{"vessel": "naval_vessel", "changes_percent": [10, NaN]}'
    resp = client.post("/sensitivity", content=raw, headers={"content-type": "application/json"})
    check_error(resp, 422, "changes_percent.1", "finite")


def test_wrong_method_on_a_job_lists_get_and_delete(client: httpx.Client) -> None:
    resp = client.put("/sensitivity/abc")
    assert resp.status_code == 405 and resp.headers["allow"] == "DELETE, GET"
    assert client.put("/sensitivity").headers["allow"] == "POST"
