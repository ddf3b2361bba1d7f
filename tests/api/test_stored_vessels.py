"""Stored vessels (POST /vessels; docs/service.md, "Stored vessels") on in-process apps over real SQLite files
and a real PostgreSQL cluster: the round trip bit for bit, the same ship again, a restart, two replicas on one
database, every refusal naming its field, tokens, limits, a study outliving its ship, every endpoint kind with
a stored id, and uncertainty on a real two-worker Dask cluster."""

from __future__ import annotations

import json
import math
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from starlette.testclient import TestClient

from backend.api.app import create_app
from backend.api.convert.common import SERIES
from backend.services.tokens import digest
from backend.settings import SecuritySettings, Settings, VesselSettings
from backend.ships import commands, integrate, simulate
from backend.ships.vessels import STORED, Vessel, VesselDefinition, get_vessel
from backend.store import StoreSettings
from tests.api.test_uncertainty import dask_cluster  # noqa: F401  # the module's fixture
from tests.conftest import new_database

ADMIN = "admin-" + uuid.uuid4().hex
STEP = {"kind": "step", "angle_deg": 10}


def app_on(url: str, **sections: Any) -> TestClient:
    """An app of its own on the database ``url`` (no warm-up: the kernels load from numba's cache)."""
    conf = Settings.from_env({"RUDDERLAB_DATABASE_URL": url})
    conf = Settings(
        store=StoreSettings(url=url, source="test"),
        gate=conf.gate,
        security=sections.pop("security", SecuritySettings(admin_digest=digest(ADMIN))),
        vessels=sections.pop("vessels", VesselSettings()),
        **sections,
    )
    return TestClient(create_app(settings=conf), base_url="http://127.0.0.1")


@pytest.fixture
def sqlite_url(tmp_path: Path) -> str:
    return f"sqlite:///{tmp_path / 'db' / 'rudderlab.sqlite3'}"


@pytest.fixture
def api(sqlite_url: str) -> Iterator[TestClient]:
    STORED.clear()
    c = app_on(sqlite_url)
    yield c
    c.app.state.store.close()  # type: ignore[attr-defined]


def kvlcc2_table() -> dict[str, float]:
    """Every stated (not derived) parameter of the built-in kvlcc2, as GET /vessels/kvlcc2 gives them."""
    return {p.name: p.value for p in get_vessel("kvlcc2").table if p.derived is None}


MMG = {"from": "table", "name": "KVLCC2 by table", "family": "mmg", "parameters": kvlcc2_table()}
BASE = {
    "from": "table",
    "name": "Naval, N_|u|r x 2",
    "base": "naval_vessel",
    "parameters": {"N_|u|r": -9.42e6},
}


def post(c: TestClient, body: dict[str, Any], status: int = 201) -> dict[str, Any]:
    r = c.post("/api/v1/vessels", json=body)
    assert r.status_code == status, r.text
    out: dict[str, Any] = r.json()
    return out


def refused(c: TestClient, body: dict[str, Any], field: str, status: int = 422) -> str:
    r = c.post("/api/v1/vessels", json=body)
    assert r.status_code == status, r.text
    assert [e["field"] for e in r.json()["errors"]] == [field], r.text
    message: str = r.json()["errors"][0]["message"]
    return message


def run(c: TestClient, vessel: str, **extra: Any) -> dict[str, Any]:
    r = c.post("/api/v1/simulations", json={"vessel": vessel, "duration_s": 60, "rudder": STEP, **extra})
    assert r.status_code == 200, r.text
    out: dict[str, Any] = r.json()
    return out


def test_the_round_trip_is_bit_identical_to_the_same_definition_in_process(api: TestClient) -> None:
    ship = post(api, MMG)
    assert ship["id"].startswith("s-") and len(ship["id"]) == 18 and ship["origin"] == "stored"
    assert ship["family"] == ship["model"] == "mmg" and ship["dof"] == 3 and ship["warnings"] == []
    assert isinstance(ship["delete_token"], str) and len(ship["delete_token"]) >= 40
    got = api.get(f"/api/v1/vessels/{ship['id']}").json()
    assert got["parameters"] == ship["parameters"] and got["delete_token"] is None
    assert {p["name"]: p["value"] for p in got["parameters"] if not p["derived"]} == MMG["parameters"]
    answer = run(api, ship["id"])
    # the definition it answered, built here: the same numbers bit for bit
    vessel = Vessel.from_definition(VesselDefinition.from_json(got["definition"]))
    compiled = (integrate.run.signatures, integrate.run_batch.signatures)
    here = simulate.simulate(vessel, commands.Step(math.radians(10.0)), duration=60.0, sample_time=0.1)
    assert (
        integrate.run.signatures,
        integrate.run_batch.signatures,
    ) == compiled  # a stored ship compiles nothing
    for api_name, (name, factor) in SERIES.items():
        if name in here.series:
            assert answer["series"][api_name] == (here.series[name] * factor).tolist(), api_name
    # and the built-in kvlcc2's own values give the built-in kvlcc2's run
    assert answer["series"] == run(api, "kvlcc2")["series"]


def test_the_same_ship_again_is_200_with_the_same_id_and_no_token(api: TestClient) -> None:
    first = post(api, BASE)
    again = post(api, {**BASE, "parameters": {"N_|u|r": -9420000}}, status=200)  # 10 for 10.0: the same
    assert again["id"] == first["id"] and again["delete_token"] is None
    other = post(api, {**BASE, "name": "another name"})
    assert other["id"] != first["id"]
    listed = api.get("/api/v1/vessels").json()
    assert [v["origin"] for v in listed].count("builtin") == 8
    assert [v["id"] for v in listed if v["origin"] == "stored"] == [first["id"], other["id"]]
    # the base's value replaced, the rest the base's
    table = {p["name"]: p["value"] for p in first["parameters"]}
    assert table["N_|u|r"] == -9.42e6 and table["K_p"] == get_vessel("naval_vessel").table.published["K_p"]


def test_a_restarted_app_on_the_same_sqlite_file_still_has_it(sqlite_url: str) -> None:
    STORED.clear()
    a = app_on(sqlite_url)
    ship = post(a, BASE)
    before = run(a, ship["id"])
    a.app.state.store.close()  # type: ignore[attr-defined]
    STORED.clear()  # a new process: nothing kept
    b = app_on(sqlite_url)
    assert b.get(f"/api/v1/vessels/{ship['id']}").status_code == 200
    after = run(b, ship["id"])
    assert {**after, "compute_ms": 0} == {**before, "compute_ms": 0}
    b.app.state.store.close()  # type: ignore[attr-defined]


def test_two_replicas_on_one_postgresql_share_stored_ships(
    request: pytest.FixtureRequest, tmp_path: Path
) -> None:
    url = new_database(request, "postgresql", tmp_path)
    STORED.clear()
    one, two = app_on(url), app_on(url)
    ship = post(one, BASE)
    STORED.clear()  # two processes: the second keeps nothing the first made
    assert two.get("/api/v1/vessels").json()[-1]["id"] == ship["id"]
    assert run(two, ship["id"])["status"] == "ok"
    assert post(two, BASE, status=200)["id"] == ship["id"]  # the same ship through the other replica
    token = {"Authorization": f"Bearer {ship['delete_token']}"}
    assert one.delete(f"/api/v1/vessels/{ship['id']}", headers=token).status_code == 204
    # deleted through one replica: the other no longer answers with the copy it kept
    r = two.post("/api/v1/simulations", json={"vessel": ship["id"], "rudder": STEP})
    assert r.status_code == 404 and r.json()["errors"][0]["field"] == "vessel"
    for c in (one, two):
        c.app.state.store.close()  # type: ignore[attr-defined]


def test_every_refusal_names_its_field(api: TestClient) -> None:
    params = dict(MMG["parameters"])
    del params["N_r"]
    message = refused(api, {**MMG, "parameters": params}, "parameters.N_r")
    assert "N_r" in message and "required parameters" in message and "R_0" in message
    message = refused(api, {**MMG, "family": "submarine"}, "family")
    assert "rpmm4" in message and "mmg" in message
    message = refused(api, {**MMG, "parameters": {**MMG["parameters"], "Q_zz": 1.0}}, "parameters.Q_zz")
    assert "N_r" in message  # the family's names listed
    message = refused(api, {**BASE, "parameters": {"N_zz": 1.0}}, "parameters.N_zz")
    assert "N_|u|r" in message
    message = refused(api, {**BASE, "parameters": {"L_pp": -1.0}}, "parameters.L_pp.value")
    assert "> 0" in message  # the base's own range
    refused(api, {**BASE, "base": "no_such_ship"}, "base")
    refused(api, {**BASE, "family": "mmg"}, "family")  # both family and base
    refused(api, {"from": "table", "name": "x", "parameters": {}}, "family")  # neither
    refused(api, {**BASE, "options": {"rudder": "two_rudders"}}, "options")  # options come with a family
    refused(api, {**MMG, "options": {"propeller": "two"}}, "options.propeller")
    refused(api, {**BASE, "from": "guess"}, "from")
    refused(api, {**BASE, "parameters": {"N_|u|r": "big"}}, "parameters.N_|u|r")
    refused(api, {**BASE, "colour": "red"}, "colour")
    refused(api, {**BASE, "name": ""}, "name")
    refused(api, {"from": "definition", "definition": {"family": "mmg"}}, "definition.name")
    r = api.post("/api/v1/simulations", json={"vessel": "s-0123456789abcdef", "rudder": STEP})
    assert r.status_code == 404 and r.json()["errors"][0]["field"] == "vessel"
    many = [{"vessel": f"s-{i:016x}", "duration_s": 5, "rudder": STEP} for i in range(65)]
    r = api.post("/api/v1/simulations/batch", json={"runs": many})
    assert r.status_code == 422 and "at most 64 stored vessels" in r.json()["errors"][0]["message"]
    # a ship from a table without windage takes no wind: refused naming the field
    ship = post(api, MMG)
    wind = {"wind": {"speed_m_s": 10, "from_deg": 90}}
    r = api.post("/api/v1/simulations", json={"vessel": ship["id"], "rudder": STEP, "environment": wind})
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "environment.wind"


def test_from_particulars_is_stored_and_runs(api: TestClient) -> None:
    body = {
        "from": "particulars",
        "name": "My feeder",
        "model": "mmg",
        "particulars": {
            "length_m": 140.0,
            "beam_m": 22.5,
            "draught_m": 8.0,
            "block_coefficient": 0.68,
            "lcg_m": -1.5,
            "yaw_gyration_radius_m": 35.0,
            "gm_m": 1.2,
            "speed_m_s": 8.5,
            "rudder_area_m2": 22.0,
            "rudder_height_m": 6.5,
            "propeller_diameter_m": 5.2,
        },
    }
    ship = post(api, body)
    # the MMG model from particulars has the roll DOF (family mmg4); its API model name stays "mmg"
    assert ship["model"] == "mmg" and ship["family"] == "mmg4" and ship["dof"] == 4
    answer = run(api, ship["id"])
    assert answer["status"] == "ok" and max(abs(h) for h in answer["series"]["heel_deg"]) > 0.0
    for name in ("kg_m", "roll_period_s", "roll_damping_ratio"):  # each default is said
        assert any(w.startswith(f"{name} not given") for w in ship["warnings"]), name
    # linearised by both methods; roll does not enter sway and yaw to first order, so the roll mode is the
    # [p, phi] block's own: the natural period and damping ratio the table was made from, exactly
    table = {p["name"]: p["value"] for p in ship["parameters"]}
    for method in ("numeric", "analytic"):
        r = api.post("/api/v1/linearizations", json={"vessel": ship["id"], "method": method})
        assert r.status_code == 200, r.text
        mode = r.json()["roll_mode"]
        assert mode["period_formula_s"] == pytest.approx(table["T_roll"], rel=1e-9)
        assert mode["natural_frequency_rad_s"] == pytest.approx(2 * math.pi / table["T_roll"], rel=1e-6)
        assert mode["damping_ratio"] == pytest.approx(table["zeta_roll"], rel=1e-6)
    assert all(p["source"] for p in ship["parameters"])  # every coefficient with its source
    assert post(api, body, status=200)["id"] == ship["id"]
    linear = post(api, {**body, "model": "linear"})
    assert (
        linear["model"] == "linear"
        and linear["family"] == "sway_yaw"
        and isinstance(linear["warnings"], list)
    )
    assert run(api, linear["id"])["status"] == "ok"
    assert api.post("/api/v1/linearizations", json={"vessel": linear["id"]}).status_code == 200
    # both take wind and waves (windage estimated from the particulars, said in a warning): a beam wind from
    # starboard and its mirror from port turn the ship by opposite, equal headings
    for made in (ship, linear):
        assert any(w.startswith("windage:") for w in made["warnings"])
        ends = []
        for from_deg in (60.0, 300.0):
            env = {"wind": {"speed_m_s": 15.0, "from_deg": from_deg}}
            body_ = {"vessel": made["id"], "rudder": {"kind": "step", "angle_deg": 0}, "environment": env}
            r = api.post("/api/v1/simulations", json=body_)
            assert r.status_code == 200, r.text
            ends.append(r.json()["series"]["heading_deg"][-1] - r.json()["series"]["heading_deg"][0])
        assert ends[0] == pytest.approx(-ends[1], rel=1e-9, abs=1e-12) and abs(ends[0]) > 0.1
    refused(api, {**body, "model": "cubic"}, "model")
    refused(
        api,
        {**body, "particulars": {**body["particulars"], "block_coefficient": 1.2}},
        "particulars.block_coefficient",
    )
    # the roll particulars out of range: each refusal names the field and what is allowed
    for name, value, allowed in (
        ("roll_damping_ratio", 1.0, "in (0, 1)"),
        ("roll_damping_ratio", 0.0, "in (0, 1)"),
        ("roll_period_s", 0.0, "> 0 s"),
        ("kg_m", -1.0, "in (0, length_m = 140) m"),
        ("kg_m", 140.0, "in (0, length_m = 140) m"),
    ):
        message = refused(
            api, {**body, "particulars": {**body["particulars"], name: value}}, f"particulars.{name}"
        )
        assert allowed in message, message
    given = post(api, {**body, "particulars": {**body["particulars"], "kg_m": 8.0, "roll_period_s": 12.0}})
    table = {p["name"]: p for p in given["parameters"]}
    assert table["KG"]["value"] == 8.0 and table["T_roll"]["value"] == 12.0
    assert table["KG"]["source"] == "given: particulars.kg_m" and table["z_H"]["value"] == 8.0 - 4.0


def test_deleting_needs_the_creators_token_or_the_admins(api: TestClient) -> None:
    ship = post(api, BASE)
    path = f"/api/v1/vessels/{ship['id']}"
    r = api.delete(path)
    assert r.status_code == 401 and r.json()["errors"][0]["field"] == "authorization"
    r = api.delete(path, headers={"Authorization": "Bearer not-the-token"})
    assert r.status_code == 403 and r.json()["errors"][0]["field"] == "authorization"
    assert api.delete(path, headers={"Authorization": f"Bearer {ship['delete_token']}"}).status_code == 204
    assert api.get(path).status_code == 404
    assert api.delete(path, headers={"Authorization": f"Bearer {ship['delete_token']}"}).status_code == 404
    other = post(api, MMG)
    assert (
        api.delete(f"/api/v1/vessels/{other['id']}", headers={"Authorization": f"Bearer {ADMIN}"}).status_code
        == 204
    )
    assert (
        api.delete("/api/v1/vessels/kvlcc2", headers={"Authorization": f"Bearer {ADMIN}"}).status_code == 404
    )


def test_the_limits_hold_and_health_publishes_them(sqlite_url: str) -> None:
    STORED.clear()
    c = app_on(sqlite_url, vessels=VesselSettings(max_stored=2, max_definition_bytes=21_000))
    limits = c.get("/api/v1/health").json()["limits"]
    assert limits["max_stored_vessels"] == 2 and limits["max_vessel_definition_bytes"] == 21_000
    a = post(c, BASE)
    post(c, {**BASE, "name": "two"})
    post(c, BASE, status=200)  # a repeat stores nothing: not refused
    assert "at most 2" in refused(c, {**BASE, "name": "three"}, "body")
    c.delete(f"/api/v1/vessels/{a['id']}", headers={"Authorization": f"Bearer {a['delete_token']}"})
    post(c, {**BASE, "name": "three"})
    # naval_vessel's definition is 20.1 kB of JSON: with 1.5 kB of description it is over
    long = {**BASE, "name": "four", "description": "x" * 1500}
    assert "at most 21000" in refused(c, long, "parameters")
    c.app.state.store.close()  # type: ignore[attr-defined]


def test_a_study_keeps_its_ships_after_they_are_deleted(api: TestClient) -> None:
    ship = post(api, BASE)
    vid = ship["id"]
    study = {
        "title": "stored ship",
        "runs": [{"label": "step", "request": {"vessel": vid, "duration_s": 30, "rudder": STEP}}],
        "manoeuvres": [{"label": "zz", "request": {"vessel": vid, "kind": "zigzag"}}],
    }
    created = api.post("/api/v1/studies", json=study)
    assert created.status_code == 201, created.text
    sid = created.json()["id"]
    assert set(created.json()["vessels"]) == {vid}
    run_before = api.get(f"/api/v1/studies/{sid}/runs/0").content
    assert (
        api.delete(
            f"/api/v1/vessels/{vid}", headers={"Authorization": f"Bearer {ship['delete_token']}"}
        ).status_code
        == 204
    )
    STORED.clear()
    assert api.get(f"/api/v1/vessels/{vid}").status_code == 404
    got = api.get(f"/api/v1/studies/{sid}").json()
    assert got["vessels"][vid] == ship["definition"]
    assert api.get(f"/api/v1/studies/{sid}/runs/0").content == run_before
    assert api.get(f"/api/v1/studies/{sid}/manoeuvres/0").status_code == 200
    report = api.get(f"/api/v1/studies/{sid}/report").text
    assert ship["name"] in report and "not a vessel of this release" not in report
    # the study's copy stores the ship again, under the same id, and the run is the same
    again = post(api, {"from": "definition", "definition": got["vessels"][vid]})
    assert again["id"] == vid
    stored_run = json.loads(run_before)
    assert run(api, vid, duration_s=30)["series"] == stored_run["series"]


def test_every_endpoint_kind_takes_a_stored_id(api: TestClient) -> None:
    vid = post(api, {**BASE, "base": "kvlcc2", "parameters": {"N_r": -0.0505}})["id"]  # windage: the base's
    env = {"wind": {"speed_m_s": 10, "from_deg": 90}, "current": {"speed_m_s": 0.5, "towards_deg": 0}}
    calls: list[tuple[str, dict[str, Any]]] = [
        ("/simulations", {"vessel": vid, "duration_s": 30, "rudder": STEP, "environment": env}),
        (
            "/simulations",
            {"vessel": vid, "duration_s": 30, "rudder": {"kind": "autopilot", "heading_deg": 10}},
        ),
        ("/simulations", {"vessel": vid, "duration_s": 30, "rudder": STEP, "model": "linear"}),
        ("/simulations/batch", {"runs": [{"vessel": vid, "duration_s": 10, "rudder": STEP}] * 2}),
        ("/linearizations", {"vessel": vid}),
        ("/dynamics", {"vessel": vid, "state": {"u_m_s": 1.0}, "rudder_rad": 0.1}),
        ("/manoeuvres", {"vessel": vid, "kind": "turning_circle"}),
        ("/sensitivity", {"vessel": vid, "parameters": ["N_r"], "changes_percent": [10], "tests": ["step"]}),
        ("/uncertainty", {"vessel": vid, "samples": 4, "simulation": {"duration_s": 10, "rudder": STEP}}),
    ]
    for path, body in calls:
        r = api.post(f"/api/v1{path}", json=body)
        assert r.status_code == 200, (path, r.text)
    assert api.get(f"/api/v1/sensitivity/options/{vid}").status_code == 200
    # the jobs: planned and run in the job worker, the ship resolved there too
    STORED.clear()
    for path, body in (
        (
            "/uncertainty",
            {"vessel": vid, "samples": 4, "mode": "job", "simulation": {"duration_s": 10, "rudder": STEP}},
        ),
        ("/sensitivity", {"vessel": vid, "parameters": ["N_r"], "changes_percent": [10], "mode": "job"}),
    ):
        r = api.post(f"/api/v1{path}", json=body)
        assert r.status_code == 202, (path, r.text)
        job = r.json()["job_id"]
        STORED.clear()  # evicted meanwhile: the worker reads it again
        deadline = time.monotonic() + 120
        while (state := api.get(f"/api/v1{path}/{job}").json())["status"] in ("queued", "running"):
            assert time.monotonic() < deadline, state
            time.sleep(0.2)
        assert state["status"] == "done", state


def test_uncertainty_on_a_dask_cluster_carries_the_definition(
    sqlite_url: str,
    dask_cluster: str,  # noqa: F811
) -> None:
    STORED.clear()
    local = app_on(sqlite_url)
    vid = post(local, BASE)["id"]
    body = {"vessel": vid, "samples": 60, "seed": 3, "simulation": {"duration_s": 20, "rudder": STEP}}
    here = local.post("/api/v1/uncertainty", json=body)
    assert here.status_code == 200, here.text
    conf = Settings.from_env({"RUDDERLAB_DASK_SCHEDULER": dask_cluster})
    remote = app_on(sqlite_url, engine=conf.engine)
    there = remote.post("/api/v1/uncertainty", json=body)
    assert there.status_code == 200, there.text
    a, b = here.json(), there.json()
    assert b["engine"] == "dask" and b["workers"] == 2  # the workers have no store: only the definition
    assert {k: v for k, v in a.items() if k not in ("engine", "workers", "compute_ms")} == {
        k: v for k, v in b.items() if k not in ("engine", "workers", "compute_ms")
    }
    for c in (local, remote):
        c.app.state.store.close()  # type: ignore[attr-defined]


def test_a_listed_summary_from_the_definition_is_the_vessels_own() -> None:
    from backend.api.convert.vessels import definition_summary, vessel_summary
    from backend.ships.vessels import VESSELS

    for v in VESSELS.values():
        assert v.definition is not None and definition_summary(v.definition) == vessel_summary(v), v.id
