"""The Ship tab (issue 26 item 3) driven by setting GUI values (no browser), against the real backend:
a ship from main particulars and from a coefficient table saved, shown with its token, link, warnings and
sourced table, listed in the Run tab's picker, run, documented in the Model tab, opened by a ``?vessel=``
link and deleted with its token; refusals beside the field. Also: the particulars' ranges of
``shared_models.particulars`` (the tab's fields) agree with the backend's own checks at every bound."""

from __future__ import annotations

import dataclasses
import json
import re
import uuid
from collections.abc import Iterator

import httpx
import numpy as np
import pytest
import viser

from backend.ships.errors import DefinitionError
from backend.ships.particulars.inputs import DEFAULT_PROPELLER, Particulars
from frontend.app import Dashboard
from frontend.client import RudderLabClient
from frontend.panels.ship import FROM_TABLE, NO_BASE
from frontend.session import Session
from frontend.state import SettingsError
from frontend.state.ship_table import parse_lines, parse_table, ship_name, table_body
from frontend.web import vessel_from_path, workspace_from_path
from shared_models.particulars import BY_NAME, EXAMPLE, PARTICULARS, refusal
from shared_models.stored_vessels import MAX_VESSEL_NAME, StoredVessel
from tests.conftest import free_port
from tests.frontend.test_session import session, wait_for

__all__ = ["session"]  # the fixture, used by name below

ID = re.compile(r"s-[0-9a-f]{16}")
# every optional particular given (so each one's range is checked too)
FULL: dict[str, float] = {
    **EXAMPLE,
    "pitch_ratio": 0.8,
    "blade_area_ratio": 0.55,
    "blades": 4,
    "trim_m": 0.5,
    "rudder_aspect_ratio": 1.9,
    "water_density_kg_m3": 1025.0,
    "rudder_rate_deg_s": 2.32,
    "max_rudder_deg": 35.0,
    "rudder_time_constant_s": 1.0,
}


def unique(name: str) -> str:
    """A name no earlier run stored: the id is the definition's hash, and a repeat has no token."""
    return f"{name} {uuid.uuid4().hex[:8]}"


# --- the particulars' table against the backend's checks ------------------------------------------------


def backend_refuses(values: dict[str, float]) -> str | None:
    """The particular the backend refuses (its field without ``particulars.``), None if it accepts."""
    try:
        Particulars.from_json(values)
    except DefinitionError as err:
        return err.field.removeprefix("particulars.")
    return None


def test_particulars_names_required_and_defaults_are_the_backends() -> None:
    fields = {f.name: f for f in dataclasses.fields(Particulars)}
    assert [p.name for p in PARTICULARS] == list(fields)
    for p in PARTICULARS:
        f = fields[p.name]
        assert p.required == (f.default is dataclasses.MISSING), p.name
        if p.required:
            continue
        backend = DEFAULT_PROPELLER.get(p.name, f.default)
        if backend is None:  # computed from others (the aspect ratio: span^2 / area)
            assert p.default is None and p.default_text, p.name
        else:
            assert p.default == pytest.approx(float(backend), rel=1e-12), p.name
    assert backend_refuses(dict(EXAMPLE)) is None and backend_refuses(dict(FULL)) is None


def test_every_range_end_is_where_the_backend_puts_it() -> None:
    """At each bound of each particular (just below, at, just above; a relative bound evaluated at the
    example's values), the tab refuses exactly when the backend does, and the particular the backend
    names is one the tab refuses."""
    checked = 0
    for p in PARTICULARS:
        for bound in (p.lower, p.upper):
            if bound is None:
                continue
            limit = bound.value(FULL)
            assert limit is not None
            step = 1.0 if p.integer else max(abs(limit), 1.0) * 1e-9
            for x in (limit - step, limit, limit + step):
                values = {**FULL, p.name: int(x) if p.integer else x}
                ours = {n for n, v in values.items() if refusal(n, float(v), values) is not None}
                theirs = backend_refuses(values)
                assert (theirs is None) == (not ours), (p.name, x, theirs, ours)
                assert theirs is None or theirs in ours, (p.name, x, theirs, ours)
                checked += 1
    # 26 particulars, 43 bounds (15 relative to another particular), 3 points each
    assert checked == 3 * sum((p.lower is not None) + (p.upper is not None) for p in PARTICULARS) == 129


def test_a_refusal_names_the_range_and_the_other_particular() -> None:
    why = refusal("beam_m", 150.0, EXAMPLE)
    assert why is not None and "(0, L_pp)" in why and "L_pp = 140 m" in why and "150" in why
    assert refusal("rudder_height_m", 8.0, EXAMPLE) is None  # (0, d]: the draught itself is allowed
    assert refusal("rudder_height_m", 8.01, EXAMPLE) is not None
    assert refusal("blades", 3.5, FULL) == "must be a whole number"
    assert BY_NAME["water_density_kg_m3"].allowed() == "in [950, 1100]"


# --- coefficient tables --------------------------------------------------------------------------------


def test_table_lines_and_files() -> None:
    assert parse_lines("name,value\nN_|u|r, -1e7\n# a comment\n\nY_v = 2.5 # trailing\nT_delta 3") == {
        "N_|u|r": -1e7,
        "Y_v": 2.5,
        "T_delta": 3.0,
    }
    with pytest.raises(ValueError, match=r"line 2 \(b\): “abc” is not a number"):
        parse_lines("a, 1\nb, abc")
    with pytest.raises(ValueError, match="line 2: a given twice"):
        parse_lines("a, 1\na, 2")
    with pytest.raises(ValueError, match="not a finite number"):
        parse_lines("a, nan")
    csv = parse_table("t.csv", b'name,value\n"N_|u|r",-1.5e7\nK_p,2\n')
    assert csv.parameters == {"N_|u|r": -1.5e7, "K_p": 2.0} and csv.family is None
    with pytest.raises(ValueError, match="line 2: 3 columns"):
        parse_table("t.csv", b"name,value\na,1,2\n")
    body = parse_table(
        "t.json", json.dumps({"from": "table", "family": "nomoto", "parameters": {"K": 1}}).encode()
    )
    assert body.family == "nomoto" and body.parameters == {"K": 1.0}
    listed = parse_table(
        "v.json", json.dumps({"family": "mmg", "parameters": [{"name": "N_r", "value": -0.05}]}).encode()
    )
    assert listed.parameters == {"N_r": -0.05} and listed.family == "mmg"
    assert parse_table("v.json", b'{"N_r": -0.05}').parameters == {"N_r": -0.05}
    with pytest.raises(ValueError, match="not valid JSON"):
        parse_table("v.json", b'{"N_r": }')
    with pytest.raises(ValueError, match="not UTF-8"):
        parse_table("v.csv", b"\xff\xfe\x00a")


def test_a_table_ships_body_names_its_base_or_its_family() -> None:
    """On a base ship, the lines and the base only (a file's options are its family's, not the base's);
    without one, the family and what the file said about it. A refusal names the request field."""
    extra = {"options": {"dof": 3}, "description": "from a file"}
    on_base = table_body("Mine", "N_r, -0.5\nY_v = 2", "naval_vessel", "mmg", extra)
    assert on_base == {
        "from": "table",
        "name": "Mine",
        "parameters": {"N_r": -0.5, "Y_v": 2.0},
        "base": "naval_vessel",
    }
    whole = table_body("Mine", "K, 1", "", "nomoto", extra)
    assert whole == {"from": "table", "name": "Mine", "parameters": {"K": 1.0}, "family": "nomoto", **extra}
    with pytest.raises(SettingsError, match=r"line 2 \(T\): “x” is not a number") as bad:
        table_body("Mine", "K, 1\nT, x", "", "nomoto", {})
    assert bad.value.field == "parameters"
    longest = "x" * MAX_VESSEL_NAME
    assert ship_name("  My feeder ") == "My feeder" and ship_name(longest) == longest
    for name in ("", "   ", "x" * (MAX_VESSEL_NAME + 1)):
        with pytest.raises(SettingsError, match=f"1 to {MAX_VESSEL_NAME} characters") as refused:
            ship_name(name)
        assert refused.value.field == "name"


# --- the tab against the backend -----------------------------------------------------------------------


def upload(handle: viser.GuiUploadButtonHandle, name: str, content: bytes) -> None:
    """A file sent through the upload button, as viser hands it over once its parts have arrived (its
    state's value, then each callback with the event)."""
    handle._impl.value = viser.UploadedFile(name, content)
    for cb in list(handle._impl.update_cb):
        cb(viser.GuiEvent(None, 0, handle))  # type: ignore[arg-type]


def stored_in_backend(api_url: str, vessel_id: str) -> dict[str, object] | None:
    r = httpx.get(f"{api_url}/api/v1/vessels/{vessel_id}", timeout=60)
    return r.json() if r.status_code == 200 else None


def run_on(session: Session, vessel_id: str) -> None:
    wait_for(
        session,
        lambda: (
            session.state.current is not None
            and session.state.current.vessel == vessel_id
            and session.state.runs_shown == session.state.runs_done
        ),
    )


def test_a_ship_from_particulars_is_saved_listed_run_documented_and_deleted(
    session: Session, api_url: str
) -> None:
    ship = session.ship
    name = unique("Test feeder")
    ship.name.value = name
    for n, x in EXAMPLE.items():
        ship.form.fields[n].box.value = x
    ship.form.fields["blades"].given.value = True  # type: ignore[union-attr]
    ship.form.fields["blades"].box.value = 5.0
    ship.save.value = True  # the click
    answer = ship.saved
    assert answer is not None and ID.fullmatch(answer.id) and answer.name == name
    token = answer.delete_token
    assert token and f"`{token}`" in ship.result.content and "Keep it" in ship.result.content
    assert f"/?vessel={answer.id}" in ship.result.content
    # the backend's warnings, shown: C_b 0.68 is outside Yoshimura & Masumoto's database (0.51-0.65);
    # the propeller is given in part (Z), so the default P/D and A_E/A_0 are said too
    assert "C_b 0.68 not in [0.51, 0.65]" in ship.warnings.content
    assert any("not given" in w for w in answer.warnings)
    # the stored ship is the one the backend serves, with blades = 5 as typed
    stored = stored_in_backend(api_url, answer.id)
    assert stored is not None and stored["name"] == name
    k_0 = next(p for p in stored["definition"]["parameters"] if p["name"] == "k_0")  # type: ignore[index]
    assert k_0["source"].startswith("Oosterveld") and "Z = 5" in k_0["description"]
    # every parameter of the answer in the table, with its source
    for p in answer.parameters:
        assert f'data-parameter="{p.name}"' in ship.table.content.replace("&#x27;", "'")
    assert "Yoshimura &amp; Masumoto (2012)" in ship.table.content and "Kijima" in ship.table.content
    # marked in the Run tab's picker, and run there
    label = f"★ {name} (stored)"
    assert label in session.controls.vessel.options and session.controls.vessel_ids[label] == answer.id
    ship.open_run.value = True
    run_on(session, answer.id)
    assert session.controls.vessel.value == label
    result = session.state.current
    assert result is not None and result.status == "ok"
    # the Model tab documents it as a built-in: its family's equations and its own sourced table
    assert isinstance(session.state.detail, StoredVessel)
    assert "stored ship" in session.model.title.content and name in session.model.title.content
    assert "Yasukawa" in session.model.equations.content and "<math" in session.model.equations.content
    assert "Propeller (" in session.model.table.content  # the particulars ship's own group, headed
    assert "A stored ship" in session.model.notes.content and "Self-propulsion" in session.model.notes.content
    # the same physics as the built-in MMG ship: a step of +10° turns both to the same side (δ > 0: port)
    r_own = result.series.yaw_rate_deg_s[-1]
    session.controls.vessel.value = "kvlcc2"
    run_on(session, "kvlcc2")
    r_kvlcc2 = session.state.current.series.yaw_rate_deg_s[-1]  # type: ignore[union-attr]
    assert np.sign(r_own) == np.sign(r_kvlcc2) != 0
    # a 140 m feeder turns faster than a 320 m tanker (L/R: rate x length / speed are alike; rate is not)
    assert abs(r_own) > abs(r_kvlcc2)
    # the Run tab on the ship, then deleted: a wrong token is refused, its own deletes it
    session.open_vessel(answer.id)
    run_on(session, answer.id)
    ship.stored.value = label  # the user picks it among the stored ships: its token is this tab's
    assert ship.token.value == token
    ship.token.value = "not-its-token"
    ship.delete.value = True
    assert "Not deleted" in ship.delete_message.content and stored_in_backend(api_url, answer.id) is not None
    ship.token.value = token
    ship.delete.value = True
    assert stored_in_backend(api_url, answer.id) is None and answer.id in ship.deleted
    assert label not in session.controls.vessel.options and label not in ship.stored.options
    run_on(session, "naval_vessel")  # the Run tab left the deleted ship for the default one


def test_a_bad_particular_is_refused_beside_its_box_and_nothing_is_sent(
    session: Session, api_url: str
) -> None:
    ship = session.ship
    before = len(httpx.get(f"{api_url}/api/v1/vessels", timeout=60).json())
    beam = ship.form.fields["beam_m"]
    beam.box.value = 150.0  # wider than long
    assert "(0, L_pp)" in beam.box.message.content and beam.box.message.visible
    assert beam.box.value == 150.0 and beam.box.text.value == "150"  # the text is kept, never clamped
    ship.save.value = True
    assert ship.saved is None and "Not saved" in ship.result.content
    assert session.notices.notifications[-1][0] == "Check the ship"
    assert session.notices.notifications[-1][1].startswith("Beam (m): must be in (0, L_pp)")
    # a longer ship makes the same beam right: its range is checked again when the length changes
    ship.form.fields["length_m"].box.value = 200.0
    assert beam.why == "" and not beam.box.message.visible
    ship.form.fields["length_m"].box.value = 140.0
    assert "L_pp = 140 m" in beam.box.message.content
    ship.form.fields["draught_m"].box.value = "eight"  # the box's own refusal: not a number
    assert "is not a number" in ship.form.fields["draught_m"].box.message.content
    ship.save.value = True
    assert ship.saved is None
    assert len(httpx.get(f"{api_url}/api/v1/vessels", timeout=60).json()) == before  # nothing stored


def test_a_table_from_a_file_copies_a_builtin_ship_that_runs_as_it_does(
    session: Session, api_url: str
) -> None:
    """A GET /vessels/{id} answer loaded as a family table (every parameter given) is the same ship: its
    run is the built-in's, to the last digit."""
    ship = session.ship
    detail = httpx.get(f"{api_url}/api/v1/vessels/nomoto_tanker", timeout=60).json()
    detail["name"] = unique("Tanker copy")
    upload(ship.upload, "nomoto_tanker.json", json.dumps(detail).encode())
    assert ship.mode.value == FROM_TABLE and ship.base.value == NO_BASE and ship.family.value == "nomoto"
    assert ship.name.value == detail["name"]
    assert parse_lines(str(ship.values.value)) == {p["name"]: p["value"] for p in detail["parameters"]}
    ship.save.value = True
    answer = ship.saved
    assert answer is not None and answer.family == "nomoto" and answer.delete_token
    session.open_vessel(answer.id)
    run_on(session, answer.id)
    own = session.state.current
    session.controls.vessel.value = "nomoto_tanker"
    run_on(session, "nomoto_tanker")
    builtin = session.state.current
    assert own is not None and builtin is not None
    assert own.series.heading_deg == builtin.series.heading_deg and len(own.time_s) > 100


def test_a_builtin_ship_changed_and_a_refused_table(session: Session, api_url: str) -> None:
    ship = session.ship
    ship.mode.value = FROM_TABLE
    ship.name.value = unique("Stiffer naval vessel")
    ship.base.value = "naval_vessel"
    assert not ship.family.visible and 'data-parameter="N_|u|r"' in ship.base_table.content
    naval = httpx.get(f"{api_url}/api/v1/vessels/naval_vessel", timeout=60).json()
    published = next(p["value"] for p in naval["parameters"] if p["name"] == "N_|u|r")
    ship.values.value = "N_r, 1"  # not one of its parameters
    ship.save.value = True
    assert ship.saved is None and session.notices.notifications[-1][0] == "The ship was refused"
    assert "has no parameter 'N_r'" in ship.values_message.content and ship.values_message.visible
    upload(ship.upload, "stiffer.csv", f"name,value\nN_|u|r,{2 * published!r}\n".encode())
    assert ship.base.value == "naval_vessel"  # a CSV names no base: the one chosen stays
    assert "background:#fff3bf" in ship.base_table.content  # the changed value highlighted in its table
    ship.save.value = True
    answer = ship.saved
    assert answer is not None and answer.family == "rpmm4"
    value = next(p.value for p in answer.parameters if p.name == "N_|u|r")
    assert value == 2 * published
    stored = stored_in_backend(api_url, answer.id)
    assert stored is not None
    row = next(p for p in stored["definition"]["parameters"] if p["name"] == "N_|u|r")  # type: ignore[index]
    assert row["value"] == 2 * published
    # the same ship again: the same id, no token (only its first creator has one)
    ship.save.value = True
    assert ship.saved is not None and ship.saved.id == answer.id and ship.saved.delete_token is None
    assert "stored before" in ship.result.content
    assert ship.tokens[answer.id] == answer.delete_token  # this tab still holds the first one
    ship.stored.value = next(lbl for lbl, vid in ship._stored.items() if vid == answer.id)
    ship.delete.value = True
    assert stored_in_backend(api_url, answer.id) is None


@pytest.fixture
def backend_api(api_url: str) -> Iterator[RudderLabClient]:
    api = RudderLabClient(api_url)
    yield api
    api.close()


def test_a_vessel_link_opens_the_tab_on_that_ship(backend_api: RudderLabClient, api_url: str) -> None:
    body = {"from": "particulars", "name": unique("Linked feeder"), "model": "linear", "particulars": EXAMPLE}
    answer = backend_api.create_vessel(body)
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    s = Session(server, backend_api, backend_api.vessels(), vessel_id=answer.id)
    try:
        run_on(s, answer.id)
        assert s.controls.vessel.value == f"★ {body['name']} (stored)"
        assert s.state.detail is not None and s.state.detail.dof == 2
        assert "Sway and yaw only" in s.model.notes.content
    finally:
        s.close()
        server.stop()
    backend_api.delete_vessel(answer.id, answer.delete_token)
    # the same link after the deletion: said, and the default ship instead
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    s = Session(server, backend_api, backend_api.vessels(), vessel_id=answer.id)
    try:
        run_on(s, "naval_vessel")
        assert (
            s.notices.notifications[0][0] == "No such vessel" and answer.id in s.notices.notifications[0][1]
        )
    finally:
        s.close()
        server.stop()


def test_vessel_links_are_sent_to_the_vessels_page(api_url: str) -> None:
    dash = Dashboard(api_url, port=free_port())
    try:
        with httpx.Client(base_url=f"http://127.0.0.1:{dash.port}", timeout=30) as http:
            sid = "s-0123456789abcdef"
            for asked, sent in (
                (f"/?vessel={sid}", f"/vessel/{sid}/"),
                ("/?vessel=kvlcc2&darkMode=", "/vessel/kvlcc2/?darkMode="),
                (f"/?vessel={sid}&study=0123456789abcdef", "/study/0123456789abcdef/"),  # the study wins
            ):
                r = http.get(asked)
                assert r.status_code == 303 and r.headers["location"] == sent, asked
            for bad in ("/?vessel=S-0123", "/?vessel=../x", "/?vessel="):
                r = http.get(bad)  # a malformed id: a plain tab of its own, the id dropped
                assert r.status_code == 303 and workspace_from_path(r.headers["location"].rstrip("/")), bad
            page = http.get(f"/vessel/{sid}/")
            assert page.status_code == 200 and "<html" in page.text.lower()
            assert "Content-Security-Policy" in page.headers
    finally:
        dash.stop()
    assert vessel_from_path(f"/vessel/{sid}") == sid and vessel_from_path("/vessel/kvlcc2/") == "kvlcc2"
    assert vessel_from_path("/vessel/x y") is None and vessel_from_path("/") is None
