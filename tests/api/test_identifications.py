"""POST /identifications against a real uvicorn process: records made by the service's own
``POST /simulations?format=csv`` export (a ship with known coefficient changes) accepted as they are and
fitted; the identified ship stored and usable; the job (202, progress, result, cancel with its token);
bad input refused with a 4xx naming the field."""

from __future__ import annotations

import time
from typing import Any

import httpx
import pytest

from tests.api.test_uncertainty import dask_cluster  # noqa: F401  # the module's fixture
from tests.conftest import backend_server

TRUTH = {"N_|u|r": 1.3, "Y_|u|v": 0.8, "N_|u|v": 1.2, "Y_ur": 0.9}
NAMES = list(TRUTH)
DURATION_S = 200.0
SAMPLE_S = 0.2
POLL_S = 0.05  # between two GETs while waiting for a job's state: a condition, not a time
HANG_GUARD_S = 600.0  # a safety net on every wait for a condition: a machine that has stalled, not time

ZIGZAG_20 = {"kind": "zigzag", "angle_deg": 20, "heading_deg": 20}
TURN_35 = {"kind": "step", "angle_deg": 35}
ZIGZAG_10 = {"kind": "zigzag", "angle_deg": 10, "heading_deg": 10}


def simulation(rudder: dict[str, Any], scales: dict[str, float] | None = None) -> dict[str, Any]:
    return {
        "vessel": "naval_vessel",
        "rudder": rudder,
        "duration_s": DURATION_S,
        "sample_time_s": SAMPLE_S,
        "parameter_scale": TRUTH if scales is None else scales,
    }


def exported_csv(client: httpx.Client, rudder: dict[str, Any]) -> str:
    resp = client.post("/simulations", params={"format": "csv"}, json=simulation(rudder))
    assert resp.status_code == 200, resp.text
    assert resp.headers["content-type"].startswith("text/csv")
    return resp.text


@pytest.fixture(scope="module")
def csvs(client: httpx.Client) -> dict[str, str]:
    return {
        "zz20": exported_csv(client, ZIGZAG_20),
        "turn35": exported_csv(client, TURN_35),
        "zz10": exported_csv(client, ZIGZAG_10),
    }


def request_body(csvs: dict[str, str], **change: Any) -> dict[str, Any]:
    return {
        "vessel": "naval_vessel",
        "parameters": NAMES,
        "records": [
            {"label": "zig-zag 20/20", "csv": csvs["zz20"]},
            {"label": "turn 35", "csv": csvs["turn35"]},
        ],
        "validation": [{"label": "zig-zag 10/10", "csv": csvs["zz10"]}],
        "save_as": "naval vessel, identified",
        **change,
    }


@pytest.fixture(scope="module")
def answer(client: httpx.Client, csvs: dict[str, str]) -> dict[str, Any]:
    resp = client.post("/identifications", json=request_body(csvs, mode="sync"), timeout=600.0)
    assert resp.status_code == 200, resp.text
    body: dict[str, Any] = resp.json()
    return body


def test_the_service_csv_export_is_a_record_as_it_is(csvs: dict[str, str], answer: dict[str, Any]) -> None:
    header = csvs["zz20"].splitlines()[0].split(",")
    # the export carries columns that are no measurement (the command): accepted, not fitted
    assert {"time_s", "rudder_deg", "rudder_command_deg", "heading_deg", "heel_deg"} <= set(header)
    assert answer["status"] == "converged"
    assert set(answer["estimates"]) == set(NAMES)
    for name, e in answer["estimates"].items():
        assert e["scale"] == pytest.approx(TRUTH[name], rel=0.01), name
        assert e["value"] == pytest.approx(e["scale"] * e["published"], rel=1e-12)
        assert e["ci95"][0] <= e["value"] <= e["ci95"][1]
    fitted = {r["label"]: r for r in answer["fit"]["records"]}
    assert set(fitted) == {"zig-zag 20/20", "turn 35"}
    zz = fitted["zig-zag 20/20"]
    # every measured channel of the export is fitted, the command is not
    assert "rudder_command_deg" not in zz["rms"]
    assert {"heading_deg", "yaw_rate_deg_s", "heel_deg", "roll_rate_deg_s", "north_m"} <= set(zz["rms"])
    assert len(zz["time_s"]) == round(DURATION_S / SAMPLE_S) + 1
    assert len(zz["model"]["heading_deg"]) == len(zz["time_s"])
    c = answer["correlation"]
    assert c["parameters"] == NAMES and len(c["matrix"]) == 4
    for i in range(4):
        assert c["matrix"][i][i] == pytest.approx(1.0)
        for j in range(4):
            assert c["matrix"][i][j] == pytest.approx(c["matrix"][j][i], abs=1e-9)
    assert answer["iterations"] > 0 and answer["runs"] > answer["iterations"]
    assert answer["method"].startswith("output-error")


def test_the_held_out_record_is_predicted_with_its_overshoots(answer: dict[str, Any]) -> None:
    (v,) = answer["validation"]["records"]
    assert v["label"] == "zig-zag 10/10" and v["kind"] == "zigzag"
    m = v["metrics"]
    rec, ident, base = (m[k]["overshoots_deg"] for k in ("record", "identified", "base"))
    assert len(rec) >= 2
    for r, i, b in zip(rec[:2], ident[:2], base[:2], strict=True):
        assert abs(i - r) < 0.3
        assert abs(i - r) < 0.2 * abs(b - r)
    assert v["rms"]["heading_deg"] < 0.2 * v["base_rms"]["heading_deg"]


def test_json_arrays_are_a_record_too(
    client: httpx.Client, csvs: dict[str, str], answer: dict[str, Any]
) -> None:
    """The JSON answer's series as arrays (heading, yaw rate and heel only): the same fit within 1 %; the
    export's CSV holds the JSON's values exactly (so either form is the same record)."""
    runs = []
    for rudder in (ZIGZAG_20, TURN_35):
        resp = client.post("/simulations", json=simulation(rudder))
        assert resp.status_code == 200
        sim = resp.json()
        s = sim["series"]
        runs.append(
            {
                "time_s": sim["time_s"],
                "rudder_deg": s["rudder_deg"],
                "heading_deg": s["heading_deg"],
                "yaw_rate_deg_s": s["yaw_rate_deg_s"],
                "heel_deg": s["heel_deg"],
            }
        )
        if rudder is ZIGZAG_20:
            lines = csvs["zz20"].splitlines()
            col = lines[0].split(",").index("heading_deg")
            assert [float(line.split(",")[col]) for line in lines[1:]] == s["heading_deg"]
    body = {"vessel": "naval_vessel", "parameters": NAMES, "records": runs, "mode": "sync"}
    resp = client.post("/identifications", json=body, timeout=600.0)
    assert resp.status_code == 200, resp.text
    arrays = resp.json()
    for name in NAMES:
        assert arrays["estimates"][name]["scale"] == pytest.approx(TRUTH[name], rel=0.01)
    assert arrays["vessel_id"] != answer["vessel_id"]  # other estimates (fewer channels): another ship


def test_rudder_bias_is_estimated_per_record_when_asked(client: httpx.Client) -> None:
    """Records whose rudder column reads 0.3 deg and -0.2 deg off the rudder that moved the ship:
    ``rudder_bias`` gives each record's bias with its standard error, the truth within 1 % again, the
    held-out record driven by its rudder less their mean, and the stored ship's notes say so."""
    offsets = (0.3, -0.2)
    runs = []
    for rudder, offset in zip((ZIGZAG_20, TURN_35), offsets, strict=True):
        resp = client.post("/simulations", json=simulation(rudder))
        assert resp.status_code == 200
        sim = resp.json()
        s = sim["series"]
        runs.append(
            {
                "time_s": sim["time_s"],
                "rudder_deg": [d + offset for d in s["rudder_deg"]],
                "heading_deg": s["heading_deg"],
                "yaw_rate_deg_s": s["yaw_rate_deg_s"],
            }
        )
    body = {
        "vessel": "naval_vessel",
        "parameters": NAMES,
        "records": runs,
        "validation": [runs[0]],
        "rudder_bias": True,
        "save_as": "naval vessel, biased rudder",
        "mode": "sync",
    }
    resp = client.post("/identifications", json=body, timeout=600.0)
    assert resp.status_code == 200, resp.text
    got = resp.json()
    for record, offset in zip(got["fit"]["records"], offsets, strict=True):
        assert record["rudder_bias_deg"] == pytest.approx(offset, abs=0.01)
        assert 0.0 < record["rudder_bias_std_error_deg"] < 0.05
    for name in NAMES:
        assert got["estimates"][name]["scale"] == pytest.approx(TRUTH[name], rel=0.01)
    assert got["validation"]["records"][0]["rudder_bias_deg"] == pytest.approx(0.05, abs=0.01)
    notes = client.get(f"/vessels/{got['vessel_id']}").json()["definition"]["notes"]
    assert any("Rudder biases estimated" in n for n in notes)


def test_the_identified_ship_is_stored_and_usable(client: httpx.Client, answer: dict[str, Any]) -> None:
    vid = answer["vessel_id"]
    assert vid is not None and vid.startswith("s-")
    resp = client.get(f"/vessels/{vid}")
    assert resp.status_code == 200, resp.text
    stored = resp.json()
    assert stored["name"] == "naval vessel, identified"
    values = {p["name"]: p["value"] for p in stored["parameters"]}
    for name, e in answer["estimates"].items():
        assert values[name] == pytest.approx(e["value"], rel=1e-12)
    base = {p["name"]: p["value"] for p in client.get("/vessels/naval_vessel").json()["parameters"]}
    assert values["K_p"] == base["K_p"]  # what was not estimated is the base's
    notes = " ".join(stored["definition"]["notes"])
    assert answer["records_sha256"] in notes and "output-error" in notes and "RMS" in notes
    # the identified ship runs wherever a vessel id does: its 20/20 zig-zag is the truth's
    ident = client.post("/simulations", json={**simulation(ZIGZAG_20, {}), "vessel": vid}).json()
    truth = client.post("/simulations", json=simulation(ZIGZAG_20)).json()
    peak = max(abs(x) for x in truth["series"]["heading_deg"])
    worst = max(
        abs(a - b)
        for a, b in zip(ident["series"]["heading_deg"], truth["series"]["heading_deg"], strict=True)
    )
    assert worst < 0.01 * peak


def test_the_identified_ship_is_deleted_with_its_token_only(
    client: httpx.Client, csvs: dict[str, str], answer: dict[str, Any]
) -> None:
    body = request_body(csvs, parameters=["N_|u|r", "Y_|u|v"], validation=[], mode="sync")
    resp = client.post("/identifications", json=body, timeout=600.0)
    assert resp.status_code == 200, resp.text
    own = resp.json()
    vid, token = own["vessel_id"], own["vessel_delete_token"]
    assert token
    assert client.delete(f"/vessels/{vid}").status_code == 401
    assert client.delete(f"/vessels/{vid}", headers={"Authorization": "Bearer nope"}).status_code == 403
    assert client.delete(f"/vessels/{vid}", headers={"Authorization": f"Bearer {token}"}).status_code == 204
    assert client.get(f"/vessels/{vid}").status_code == 404


def wait_for(what: str, condition: Any) -> Any:
    deadline = time.monotonic() + HANG_GUARD_S
    while not (value := condition()):
        assert time.monotonic() < deadline, f"never: {what}"
        time.sleep(POLL_S)
    return value


def test_a_job_gives_the_answer_at_once_would(
    client: httpx.Client, csvs: dict[str, str], answer: dict[str, Any]
) -> None:
    accepted = client.post("/identifications", json=request_body(csvs, mode="job"))
    assert accepted.status_code == 202, accepted.text
    job = accepted.json()
    assert accepted.headers["location"].endswith(f"/identifications/{job['job_id']}")
    assert job["cancel_token"] and job["status"] in ("queued", "running")

    def ended() -> dict[str, Any] | None:
        j: dict[str, Any] = client.get(f"/identifications/{job['job_id']}").json()
        return j if j["status"] not in ("queued", "running") else None

    done = wait_for("the job ends", ended)
    assert done["status"] == "done" and done["progress"] == 1.0, done
    assert done["cancel_token"] is None
    result = done["result"]
    skip = {"compute_ms", "vessel_delete_token"}
    assert {k: v for k, v in result.items() if k not in skip} == {
        k: v for k, v in answer.items() if k not in skip
    }
    # the ship was stored already (the same definition): a repeat, not a new ship
    assert result["vessel_id"] == answer["vessel_id"]


def test_a_running_job_is_cancelled_with_its_token_only(client: httpx.Client, csvs: dict[str, str]) -> None:
    big = request_body(csvs, starts=8, seed=3, parameters=None)
    accepted = client.post("/identifications", json={**big, "mode": "job"})
    assert accepted.status_code == 202, accepted.text
    job_id, token = accepted.json()["job_id"], accepted.json()["cancel_token"]
    wait_for("progress", lambda: client.get(f"/identifications/{job_id}").json()["progress"] > 0)
    assert client.delete(f"/identifications/{job_id}").status_code == 401
    wrong = client.delete(f"/identifications/{job_id}", headers={"Authorization": "Bearer nope"})
    assert wrong.status_code == 403
    stopped = client.delete(f"/identifications/{job_id}", headers={"Authorization": f"Bearer {token}"})
    assert stopped.status_code == 200, stopped.text
    j = stopped.json()
    assert j["status"] == "cancelled" and j["result"] is None and 0 < j["progress"] < 1
    assert client.get("/identifications/nope").status_code == 404


# --- refusals ---------------------------------------------------------------------------------------


def _arrays(n: int = 40) -> dict[str, Any]:
    t = [0.5 * i for i in range(n)]
    return {"time_s": t, "rudder_deg": [min(10.0, x) for x in t], "heading_deg": [0.1 * x for x in t]}


def _csv(cols: dict[str, list[float]]) -> str:
    names = list(cols)
    rows = zip(*(cols[n] for n in names), strict=True)
    return ",".join(names) + "\n" + "".join(",".join(repr(x) for x in r) + "\n" for r in rows)


def _without(d: dict[str, Any], key: str) -> dict[str, Any]:
    return {k: v for k, v in d.items() if k != key}


def _changed(key: str, index: int, value: Any) -> dict[str, Any]:
    a = _arrays()
    a[key] = list(a[key])
    a[key][index] = value
    return a


def _short(key: str) -> dict[str, Any]:
    a = _arrays()
    a[key] = a[key][:-1]
    return a


LONG = {"time_s": [20.0 * i for i in range(400)], "rudder_deg": [1.0] * 400, "heading_deg": [0.0] * 400}
# 3000 s at 1 s samples: within every per-run limit, but too much work to be answered at once
SLOW = {"time_s": [1.0 * i for i in range(3001)], "rudder_deg": [5.0] * 3001, "heading_deg": [0.0] * 3001}
BEYOND = _changed("rudder_deg", 5, 50.0)  # the naval vessel's delta_max: 45 deg


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"records": [_without(_arrays(), "rudder_deg")]}, "records.0.rudder_deg"),
        ({"records": [{"csv": _csv(_without(_arrays(), "rudder_deg"))}]}, "records.0.csv"),
        ({"records": [_changed("time_s", 5, 1.0)]}, "records.0.time_s"),
        ({"records": [_short("heading_deg")]}, "records.0.heading_deg"),
        ({"records": [_arrays(5)]}, "records.0.time_s"),
        ({"records": [{"csv": _csv(_changed("heading_deg", 3, float("nan")))}]}, "records.0.csv"),
        ({"records": [{"csv": _csv(_changed("heading_deg", 3, float("inf")))}]}, "records.0.csv"),
        ({"records": [BEYOND]}, "records.0.rudder_deg"),
        ({"records": [_arrays()], "validation": [BEYOND]}, "validation.0.rudder_deg"),
        ({"parameters": ["N_nope"]}, "parameters.0"),
        ({"parameters": ["L_pp"]}, "parameters.0"),
        ({"records": [LONG]}, "records.0.time_s"),
        ({"records": [{**_arrays(), "csv": _csv(_arrays())}]}, "records.0"),
        ({"records": [{"label": "nothing"}]}, "records.0"),
        ({"records": []}, "records"),
        ({"records": [{**_arrays(), "noise": {"heel_deg": 0.1}}]}, "records.0.noise.heel_deg"),
        ({"starts": 9}, "starts"),
        ({"bounds": {"Y_|u|v": [0.5, 2.0]}}, "bounds.Y_|u|v"),  # not among the parameters estimated
        ({"bounds": {"N_|u|r": [2.0, 0.5]}}, "bounds.N_|u|r"),  # lo >= hi
        ({"bounds": {"N_|u|r": [0.5]}}, "bounds.N_|u|r"),
        ({"parameters": ["I_xx"], "bounds": {"I_xx": [-1.0, 2.0]}}, "bounds.I_xx"),  # I_xx > 0: factor > 0
        ({"bounds": {"N_|u|r": [0.5, "2"]}}, "bounds.N_|u|r.1"),  # a string is no number
        ({"initial_speed_m_s": -1}, "initial_speed_m_s"),
        ({"initial_speed_m_s": 1e-310}, "initial_speed_m_s"),  # below the ship's minimum, 1.6 m/s
        ({"vessel": "nomoto_tanker", "parameters": None}, "parameters"),  # no sway: no sensitivity measure
        ({"records": [SLOW, SLOW], "mode": "sync", "starts": 8}, "mode"),
    ],
)
def test_bad_input_is_refused_naming_the_field(
    client: httpx.Client, change: dict[str, Any], field: str
) -> None:
    body = {"vessel": "naval_vessel", "parameters": ["N_|u|r"], "records": [_arrays()], **change}
    resp = client.post("/identifications", json=body)
    assert resp.status_code == 422, resp.text
    fields = [e["field"] for e in resp.json()["errors"]]
    assert field in fields, resp.text


def test_more_parameters_than_the_records_determine_is_refused(client: httpx.Client) -> None:
    straight = {"time_s": [0.5 * i for i in range(40)], "rudder_deg": [0.0] * 40, "heading_deg": [0.0] * 40}
    body = {"vessel": "naval_vessel", "parameters": ["N_|u|r", "Y_|u|v"], "records": [straight]}
    resp = client.post("/identifications", json=body)
    assert resp.status_code == 422, resp.text
    (err,) = resp.json()["errors"]
    assert err["field"].startswith("parameters") and "cannot determine" in err["message"]


def test_an_unknown_vessel_is_a_404(client: httpx.Client) -> None:
    body = {"vessel": "no_such_ship", "parameters": ["N_|u|r"], "records": [_arrays()]}
    resp = client.post("/identifications", json=body)
    assert resp.status_code == 404, resp.text


def test_a_stored_ship_is_a_base_too(client: httpx.Client) -> None:
    """The identified ship of a stored base is stored on that base; the base's own changes are kept."""
    from backend.api.routes.identifications import EXAMPLE

    made = client.post(
        "/vessels",
        json={"from": "table", "name": "my naval", "base": "naval_vessel", "parameters": {"K_p": -6.0e5}},
    )
    assert made.status_code in (200, 201), made.text
    base_id = made.json()["id"]
    resp = client.post("/identifications", json={**EXAMPLE, "vessel": base_id, "save_as": "mine, identified"})
    assert resp.status_code == 200, resp.text
    answer = resp.json()
    assert answer["vessel"] == base_id
    stored = client.get(f"/vessels/{answer['vessel_id']}").json()
    values = {p["name"]: p["value"] for p in stored["parameters"]}
    assert values["K_p"] == -6.0e5
    assert values["N_|u|r"] == pytest.approx(answer["estimates"]["N_|u|r"]["value"], rel=1e-12)
    assert base_id in stored["definition"]["source"]


def test_a_jobs_progress_stays_below_1_until_it_is_done() -> None:
    """Progress counts model runs against a usual fit's; a fit that takes more never shows 1 running."""
    from backend.services import identification_job

    class FakeRunning:
        def __init__(self) -> None:
            self.request_json = identification_job.wrap('{"x": 1}', None)
            self.plan = 20
            self.budget = None
            self.done = 0
            self.reported: list[float] = []

        def advance(self, units: int, rows: list[bytes] | None = None) -> None:
            self.done += units
            self.reported.append(self.done / self.plan)

    def runner(request: str, owner: str | None, budget: Any, progress: Any) -> bytes:
        assert request == '{"x":1}' and owner is None
        for _ in range(5):
            progress(10)  # 50 runs of a plan of 20
        return b"{}"

    kind = identification_job.IdentificationKind(lambda _: 20, runner)
    fake = FakeRunning()
    assert kind.run(fake) == b"{}"  # type: ignore[arg-type]
    assert len(fake.reported) == 5  # every chunk still reported (the store's cancel flag is read then)
    assert max(fake.reported) < 1.0 and fake.reported[0] == 0.5


def test_several_starts_on_a_two_worker_dask_cluster_give_the_local_numbers(
    client: httpx.Client,
    csvs: dict[str, str],
    dask_cluster: str,  # noqa: F811
) -> None:
    """Issue 27: "several starts when asked (on Dask when configured)". A job's starts are independent
    fits: on a service with RUDDERLAB_DASK_SCHEDULER each is a task of the cluster (a self-contained
    input: the ship by id or definition, the records, the weights, the starting point), and the answer is
    the local one to 1e-6. Not bit for bit: a local fit reuses runs of the problem's cache that were
    integrated in batches of another composition, and the batched kernel's lanes round their last bits
    differently (1e-9 relative seen), so a fit may take another evaluation or two, and the stored ship's
    id, a hash of its values, differs too."""
    body = request_body(csvs, starts=3, seed=5, mode="job")

    def result(c: httpx.Client) -> dict[str, Any]:
        accepted = c.post("/identifications", json=body)
        assert accepted.status_code == 202, accepted.text
        job_id = accepted.json()["job_id"]

        def ended() -> dict[str, Any] | None:
            j: dict[str, Any] = c.get(f"/identifications/{job_id}").json()
            return j if j["status"] not in ("queued", "running") else None

        done = wait_for("the job ends", ended)
        assert done["status"] == "done", done
        out: dict[str, Any] = done["result"]
        return out

    local = result(client)
    with (
        backend_server(RUDDERLAB_DASK_SCHEDULER=dask_cluster) as (base, _),
        httpx.Client(base_url=f"{base}/api/v1", timeout=300) as c,
    ):
        remote = result(c)
    assert (local["engine"], local["workers"]) == ("local", None)
    assert (remote["engine"], remote["workers"]) == ("dask", 2)
    # what the fit found: the same to 1e-6; what is made of the records' tiny residuals (noise-free
    # records: the noise levels, standard errors and correlations estimated from them) follows the last
    # bits, and the fits' own counts may differ by an evaluation or two
    for name, e in local["estimates"].items():
        r = remote["estimates"][name]
        assert r["value"] == pytest.approx(e["value"], rel=1e-6) and r["at_bound"] == e["at_bound"], name
    assert remote["status"] == local["status"] and remote["selection"] == local["selection"]
    assert remote["correlation"]["parameters"] == local["correlation"]["parameters"]
    for row_r, row_l in zip(remote["correlation"]["matrix"], local["correlation"]["matrix"], strict=True):
        assert row_r == pytest.approx(row_l, abs=1e-3)
    for vr, vl in zip(remote["validation"]["records"], local["validation"]["records"], strict=True):
        assert_close(vr["metrics"], vl["metrics"])
    assert local["iterations"] > 0 and all(
        abs(e["scale"] - TRUTH[n]) < 0.01 for n, e in local["estimates"].items()
    )


def assert_close(a: Any, b: Any, where: str = "") -> None:
    """``a`` and ``b`` equal in structure, text and counts, and their floats within 1e-6 (relative, or
    1e-9 absolute near zero)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a:
            assert_close(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_close(x, y, f"{where}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-6, abs=1e-9), where
    else:
        assert a == b, where
