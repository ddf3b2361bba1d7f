"""Vessel listing and details (in-process; the full API suite runs against a real uvicorn process)."""

from __future__ import annotations

from fastapi.testclient import TestClient

from backend.api.app import app
from backend.ships.vessels import VESSELS
from shared_models import VesselDetail

client = TestClient(app)


def test_get_health_ok() -> None:
    body = client.get("/api/v1/health").json()
    assert body["status"] == "ok" and body["version"]


def test_list_vessels_has_the_seed_ships() -> None:
    body = client.get("/api/v1/vessels").json()
    assert {v["id"] for v in body} == {"container_rpmm", "naval_vessel"}
    naval = next(v for v in body if v["id"] == "naval_vessel")
    assert naval["length_m"] == 48.0 and naval["nominal_speed_m_s"] == 8.0 and naval["dof"] == 4


def test_read_vessel_lists_every_parameter() -> None:
    for vessel_id, vessel in VESSELS.items():
        detail = VesselDetail.model_validate(client.get(f"/api/v1/vessels/{vessel_id}").json())
        assert [p.name for p in detail.parameters] == list(vessel.table.names)
        by_name = {p.name: p for p in detail.parameters}
        assert by_name["delta_max"].unit == "deg"
    naval = VesselDetail.model_validate(client.get("/api/v1/vessels/naval_vessel").json())
    assert naval.steering.time_constant_s == 0.2 and naval.steering.max_rate_deg_s == 20.0


def test_read_vessel_unknown_id_is_404_listing_ids() -> None:
    resp = client.get("/api/v1/vessels/titanic")
    assert resp.status_code == 404
    assert "container_rpmm" in resp.json()["detail"] and "naval_vessel" in resp.json()["detail"]
