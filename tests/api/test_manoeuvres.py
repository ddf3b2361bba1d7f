"""POST /manoeuvres and /manoeuvres/report against the real server: the REST results equal the physics
core's, every kind answers, bad settings get a 422 naming the field."""

from __future__ import annotations

import math

import httpx
import pytest

from backend.ships.manoeuvres import Setup, runs
from backend.ships.vessels import get_vessel


def post(client: httpx.Client, body: dict[str, object], path: str = "/manoeuvres") -> httpx.Response:
    return client.post(path, json=body)


def test_turning_circle_equals_the_physics_core(client: httpx.Client) -> None:
    resp = post(client, {"vessel": "naval_vessel", "kind": "turning_circle", "side": "starboard"})
    assert resp.status_code == 200, resp.text
    got = resp.json()
    core = runs.turning_circle(Setup(get_vessel("naval_vessel")), "starboard").turning
    assert core is not None
    m = got["metrics"]
    assert m["advance_m"] == pytest.approx(core.advance, rel=1e-12)
    assert m["tactical_diameter_m"] == pytest.approx(core.tactical_diameter, rel=1e-12)
    assert m["steady_turning_diameter_m"] == pytest.approx(core.steady_diameter, rel=1e-12)
    assert m["speed_loss_percent"] == pytest.approx(100 * core.speed_loss, rel=1e-12)  # type: ignore[operator]
    assert [h["heading_change_deg"] for h in m["heading_marks"]] == pytest.approx([90, 180, 270, 360])
    assert got["rudder_deg"] == pytest.approx(35.0) and got["execute_s"] == 10.0
    assert len(got["time_s"]) == len(got["series"]["heading_deg"]) == len(got["series"]["north_m"])
    # the run ends after whole turns to starboard (heading increasing), at least two
    turns = got["series"]["heading_deg"][-1] / 360.0
    assert turns >= 2 - 1e-3 and turns == pytest.approx(round(turns), abs=0.01)
    names = [c["name"] for c in got["criteria"]]
    assert names == ["advance", "tactical diameter"]
    td = got["criteria"][1]
    assert td["limit"] == pytest.approx(5 * 48.0) and td["passed"] == (td["value"] <= td["limit"])


@pytest.mark.parametrize(
    ("kind", "extra", "metric"),
    [
        ("zigzag", {"rudder_deg": 20, "heading_deg": 20}, "first_overshoot_deg"),
        ("initial_turning", {}, "initial_turning_distance_m"),
        ("pullout", {"side": "starboard"}, "residual_yaw_rate_deg_s"),
        ("spiral", {"spiral_angles_deg": [10, 5, 0], "hold_s": 120}, "hysteresis_width_deg"),
    ],
)
def test_every_kind_answers(client: httpx.Client, kind: str, extra: dict[str, object], metric: str) -> None:
    resp = post(client, {"vessel": "naval_vessel", "kind": kind, **extra})
    assert resp.status_code == 200, resp.text
    got = resp.json()
    assert got["kind"] == kind and got["status"] == "ok" and got["messages"] == []
    assert got["metrics"][metric] is not None


def test_zigzag_overshoots_equal_the_core(client: httpx.Client) -> None:
    got = post(client, {"vessel": "container_rpmm", "kind": "zigzag", "side": "starboard"}).json()
    core = runs.zigzag(Setup(get_vessel("container_rpmm")), "starboard").zigzag
    assert core is not None
    m = got["metrics"]
    assert [m["first_overshoot_deg"], m["second_overshoot_deg"], m["third_overshoot_deg"]] == pytest.approx(
        [math.degrees(o.angle) for o in core.overshoots[:3]], rel=1e-12
    )
    assert m["reversal_times_s"] == pytest.approx(list(core.reversals), rel=1e-12)
    assert {c["name"] for c in got["criteria"]} == {
        "10/10 zig-zag first overshoot",
        "10/10 zig-zag second overshoot",
    }


def test_spiral_curve(client: httpx.Client) -> None:
    got = post(
        client, {"vessel": "naval_vessel", "kind": "spiral", "spiral_angles_deg": [10, 0], "hold_s": 150}
    ).json()
    pts = got["metrics"]["spiral"]
    assert [p["rudder_deg"] for p in pts] == pytest.approx([10, 0, -10, 0, 10])
    assert [p["branch"] for p in pts] == ["down", "down", "down", "up", "up"]
    assert pts[0]["yaw_rate_deg_s"] == pytest.approx(-pts[2]["yaw_rate_deg_s"], rel=1e-6)
    assert got["metrics"]["hysteresis_width_deg"] == 0.0


def test_report(client: httpx.Client) -> None:
    resp = post(client, {"vessel": "naval_vessel"}, "/manoeuvres/report")
    assert resp.status_code == 200, resp.text
    got = resp.json()
    kinds = [(m["kind"], m["side"]) for m in got["manoeuvres"]]
    assert kinds.count(("turning_circle", "port")) == 1 and kinds.count(("zigzag", "starboard")) == 2
    assert all(m["series"] is None and m["time_s"] is None for m in got["manoeuvres"])
    crit = {c["name"]: c for c in got["criteria"]}
    assert len(crit) == 6
    assert crit["10/10 zig-zag first overshoot"]["limit"] == 10.0  # L/V = 6 s < 10 s
    tcs = [m for m in got["manoeuvres"] if m["kind"] == "turning_circle"]
    assert crit["advance"]["value"] == max(m["metrics"]["advance_m"] for m in tcs)
    assert any("astern" in n for n in got["notes"])


def test_diverged_manoeuvre_is_200(client: httpx.Client) -> None:
    body = {"vessel": "container_rpmm", "kind": "turning_circle", "parameters": {"GM": -0.5, "BM": 0.0}}
    resp = post(client, body)
    assert resp.status_code == 200, resp.text
    got = resp.json()
    assert got["status"] == "diverged" and any("capsized" in m for m in got["messages"])
    assert got["metrics"]["steady_turning_diameter_m"] is None


@pytest.mark.parametrize(
    ("body", "status", "field"),
    [
        ({"vessel": "naval_vessel", "kind": "turning_circle", "rudder_deg": 50}, 422, "rudder_deg"),
        (
            {"vessel": "naval_vessel", "kind": "zigzag", "rudder_deg": 25, "steering": {"max_angle_deg": 20}},
            422,
            "rudder_deg",
        ),
        ({"vessel": "naval_vessel", "kind": "zigzag", "heading_deg": 95}, 422, "heading_deg"),
        ({"vessel": "naval_vessel", "kind": "spin"}, 422, "kind"),
        ({"vessel": "naval_vessel", "kind": "pullout", "side": "up"}, 422, "side"),
        ({"vessel": "naval_vessel", "kind": "spiral", "hold_s": 3000}, 422, "hold_s"),
        ({"vessel": "naval_vessel", "kind": "spiral", "spiral_angles_deg": [60]}, 422, "spiral_angles_deg"),
        ({"vessel": "naval_vessel", "kind": "zigzag", "speed_m_s": -1}, 422, "speed_m_s"),
        ({"vessel": "naval_vessel", "kind": "zigzag", "parameters": {"N_nope": 1}}, 422, "parameters.N_nope"),
        ({"vessel": "titanic", "kind": "zigzag"}, 404, "vessel"),
        ({"vessel": "naval_vessel", "kind": "turning_circle", "heading_deg": 10}, 422, "heading_deg"),
        ({"vessel": "naval_vessel", "kind": "spiral", "rudder_deg": 10}, 422, "rudder_deg"),
        ({"vessel": "naval_vessel", "kind": "zigzag", "hold_s": 100}, 422, "hold_s"),
        ({"vessel": "naval_vessel", "kind": "spiral", "spiral_angles_deg": [0]}, 422, "spiral_angles_deg"),
        ({"vessel": "naval_vessel", "kind": "spiral", "hold_s": 5}, 422, "hold_s"),
    ],
)
def test_bad_settings(client: httpx.Client, body: dict[str, object], status: int, field: str) -> None:
    resp = post(client, body)
    assert resp.status_code == status, resp.text
    fields = [e["field"] for e in resp.json()["errors"]]
    assert any(f == field or f.startswith(field) for f in fields), fields


def test_steering_limit_sets_the_default_turning_rudder(client: httpx.Client) -> None:
    body = {"vessel": "naval_vessel", "kind": "turning_circle", "steering": {"max_angle_deg": 30}}
    got = post(client, body).json()
    assert got["rudder_deg"] == pytest.approx(30.0)
    assert max(abs(x) for x in got["series"]["rudder_deg"]) == pytest.approx(30.0, rel=1e-9)
