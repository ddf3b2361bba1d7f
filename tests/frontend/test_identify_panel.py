"""The Identify tab driven by setting GUI values (no browser), against the real backend: the Run tab's run
of the naval vessel with N_|u|r changed by +30 % is the record (the service's own CSV, unchanged), the fit
finds the change, the overlay, estimates and heat map show it, and the identified ship opens in the Run
tab and sails the record again. Bad records are refused beside the upload, naming the field."""

from __future__ import annotations

import numpy as np
import pytest
import viser

from frontend.figures import identification as figures
from frontend.panels.identify import choosable
from frontend.session import Session
from frontend.state import events as ev
from tests.frontend.test_session import session, wait_for

__all__ = ["session"]

TRUTH = 1.3  # N_|u|r of the record's ship, a factor on the published value


def change_n_ur(session: Session, percent: float) -> None:
    p = session.params
    runs = session.state.runs_done
    p.choice.value = next(lbl for lbl, name in p.by_label.items() if name == "N_|u|r")
    p.percent.value = percent
    wait_for(session, lambda: session.state.runs_shown > runs)
    assert dict(session.state.settings.edits)["N_|u|r"].percent == percent


def identify(session: Session, parameters: list[str]) -> None:
    """Tick ``parameters`` and click Identify; return once the identification ended (answered or refused)
    and the panel drew it."""
    panel = session.identify
    panel.suggested.value = False
    for name in parameters:
        panel.boxes[name].value = True
    ended: list[object] = []
    session.events.on(ev.IdentificationDone, ended.append)  # announced after the answer or the refusal
    panel.run.value = True  # the button's callback
    wait_for(session, lambda: bool(ended), timeout=400)


def upload(handle: viser.GuiUploadButtonHandle, name: str, content: bytes) -> None:
    """What viser does when the browser's upload of a file is complete (viser/_gui_api.py: the file into
    the handle's value, then its callbacks); a handle's value cannot be set from Python."""
    handle._impl.value = viser.UploadedFile(name, content)
    for cb in handle._impl.update_cb:
        cb(viser.GuiEvent(client=None, client_id=None, target=handle))  # type: ignore[arg-type]


def axis_of(fig: object, title: str) -> str:
    """The trace's y-axis name ("y3") of the subplot whose y-axis is titled ``title``."""
    layout = fig.layout  # type: ignore[attr-defined]
    for key in layout:
        if key.startswith("yaxis") and layout[key].title.text == title:
            return "y" + key.removeprefix("yaxis")
    raise AssertionError(f"no subplot titled {title!r}")


def test_the_parameter_boxes_list_what_can_be_estimated(session: Session) -> None:
    detail = session.state.detail
    assert detail is not None and session.identify.base.value == "naval_vessel"
    hydro, other = choosable(detail)
    by_name = {p.name: p for p in detail.parameters}
    assert "N_|u|r" in hydro and "Y_|u|v" in hydro
    for name in (*hydro, *other):  # each one a factor can change, used by the model
        p = by_name[name]
        assert p.value != 0.0 and not p.derived and not p.unused and p.group != "steering"
    assert "N_v|v|" not in hydro  # zero in the published set
    assert "K_phiphiphi" not in hydro  # derived
    assert "B" not in other  # the 3D hull's, not the dynamics'
    assert set(session.identify.boxes) == {*hydro, *other}
    # the suggested parameters (null) are the default: the boxes wait, disabled
    assert session.identify.suggested.value and all(b.disabled for b in session.identify.boxes.values())


def test_the_run_tabs_run_is_a_record_whose_change_is_found_and_opens(session: Session) -> None:
    change_n_ur(session, 30.0)
    record = session.state.current
    assert record is not None
    identify(session, ["N_|u|r", "K_p"])
    panel, resp = session.identify, session.state.identification
    assert resp is not None, panel.text.content
    est = resp.estimates["N_|u|r"]
    assert est.scale == pytest.approx(TRUTH, rel=0.01)
    assert est.value == pytest.approx(TRUTH * est.published, rel=0.01)
    assert resp.estimates["K_p"].scale == pytest.approx(1.0, rel=0.01)  # K_p was not changed
    assert est.ci95_scale[0] <= est.scale <= est.ci95_scale[1] and not est.at_bound
    assert f"**{est.scale:.4f}**" in panel.estimates.content and "N_\\|u\\|r" in panel.estimates.content
    # the progress was shown, ending at the job's end
    progress = session.state.identification_progress
    assert progress and progress[-1] == 1.0 and progress == sorted(progress)
    assert not panel.progress.visible and panel.cancel.disabled

    # the overlay: record and model on heading and yaw rate, the record being the Run tab's run
    overlay = panel.plots[0].figure
    assert panel.plots[0].visible and not panel.plots[1].visible
    for title, series in (
        ("ψ (deg)", record.series.heading_deg),
        ("r (deg/s)", record.series.yaw_rate_deg_s),
    ):
        axis = axis_of(overlay, title)
        traces = {tr.name: tr for tr in overlay.data if tr.yaxis == axis}
        assert set(traces) == {"record", "identified model"}
        measured = np.asarray(traces["record"].y, dtype=float)
        model = np.asarray(traces["identified model"].y, dtype=float)
        np.testing.assert_allclose(measured, series, atol=1e-3)  # the CSV's values, 3 decimals or more
        span = float(np.ptp(measured))
        assert span > 1.0 and float(np.max(np.abs(model - measured))) < 0.01 * span  # fitted closely

    # the heat map: one row and one column per estimate, symmetric, 1 on the diagonal
    heat = panel.heat.figure.data[0]
    z = np.asarray(heat.z, dtype=float)
    assert z.shape == (2, 2) and list(heat.x) == list(heat.y) == resp.correlation.parameters
    assert sorted(heat.x) == ["K_p", "N_|u|r"]
    np.testing.assert_allclose(np.diag(z), 1.0)
    np.testing.assert_allclose(z, z.T)
    assert panel.heat.visible

    # the identified ship: stored, in the Run tab's picker, and it sails the record's run again
    ship = resp.vessel_id
    assert ship is not None and ship in panel.ship.content and not panel.open.disabled
    runs = session.state.runs_shown
    panel.open.value = True
    wait_for(
        session,
        lambda: (
            session.state.runs_shown > runs
            and session.state.current is not None
            and session.state.current.vessel == ship
        ),
    )
    # in the picker as a stored ship, as the Ship tab's are
    assert session.controls.vessel_id() == ship and session.controls.vessel.value.startswith("★ ")
    assert session.controls.vessel.value in session.controls.vessel.options
    assert ship in session.ship._stored.values()  # the Ship tab's list of stored ships has it too
    assert session.state.settings.edits == ()  # the ship itself, no change on top
    again = session.state.current
    assert again is not None
    np.testing.assert_allclose(again.series.heading_deg, record.series.heading_deg, atol=0.01 * span)
    # the Identify tab's base follows the Run tab's vessel: the identified ship, to refine further
    assert panel.base.value == ship


def test_a_record_without_rudder_is_refused_beside_the_upload(session: Session) -> None:
    panel = session.identify
    t = np.arange(0.0, 20.0, 0.5)
    text = "time_s,heading_deg\n" + "".join(f"{x},{0.1 * x}\n" for x in t)
    upload(panel.upload, "no_rudder.csv", text.encode())
    assert panel.source.value == "An uploaded CSV"
    assert "no_rudder.csv" in panel.record_note.content and "40 rows" in panel.record_note.content
    identify(session, ["N_|u|r"])
    note = panel.record_note.content
    assert "records.0.csv" in note and "rudder_deg" in note, note
    assert panel.text.content.startswith("⚠") and session.state.identification is None
    assert not panel.run.disabled


def test_an_uploaded_record_with_a_validation_record(session: Session) -> None:
    """The record and a held-out 10/10 zig-zag uploaded as the service's own CSV files: the validation
    names the manoeuvre, its overshoots beside the record's, and its overlay follows the fitted one's."""
    from shared_models.simulation import SimulationRequest

    api = session.worker.api

    def csv_of(rudder: dict[str, object]) -> bytes:
        req = SimulationRequest.model_validate(
            {
                "vessel": "naval_vessel",
                "duration_s": 150.0,
                "rudder": rudder,
                "parameter_scale": {"N_|u|r": TRUTH},
            }
        )
        return api.simulation_file(req, "csv")

    panel = session.identify
    upload(panel.upload, "step.csv", csv_of({"kind": "step", "angle_deg": 10.0}))
    zigzag = {"kind": "zigzag", "angle_deg": 10.0, "heading_deg": 10.0}
    upload(panel.validation_upload, "zz10.csv", csv_of(zigzag))
    assert "zz10.csv" in panel.validation_note.content and not panel.validation_clear.disabled
    identify(session, ["N_|u|r"])
    resp = session.state.identification
    assert resp is not None, panel.text.content
    assert resp.estimates["N_|u|r"].scale == pytest.approx(TRUTH, rel=0.01)
    (val,) = resp.validation.records
    assert val.kind == "zigzag"
    record_m, ident_m = val.metrics["record"], val.metrics["identified"]
    assert record_m is not None and ident_m is not None and record_m.overshoots_deg
    # the identified ship predicts the held-out zig-zag's overshoots (the record's own ship: the truth)
    np.testing.assert_allclose(ident_m.overshoots_deg[:2], record_m.overshoots_deg[:2], atol=0.05)
    assert "**Validation: zz10.csv** (a zig-zag)" in panel.validation.content
    assert f"{record_m.overshoots_deg[0]:.2f}°" in panel.validation.content
    assert panel.plots[1].visible and "Validation: zz10.csv" in panel.plots[1].figure.layout.title.text
    assert figures.aspect_of(2) < panel.plots[1].aspect


def test_a_rudder_bias_is_estimated_when_ticked_and_shown(session: Session) -> None:
    """A record whose rudder column reads 0.3 deg off the rudder that moved the ship, fitted with
    "Estimate a rudder bias" ticked: the request asks for it, the answer's bias is the offset, the
    estimate is the truth's and the summary shows the bias."""
    from shared_models.simulation import SimulationRequest

    req = SimulationRequest.model_validate(
        {
            "vessel": "naval_vessel",
            "duration_s": 150.0,
            "rudder": {"kind": "zigzag", "angle_deg": 10.0, "heading_deg": 10.0},
            "parameter_scale": {"N_|u|r": TRUTH},
        }
    )
    lines = session.worker.api.simulation_file(req, "csv").decode().splitlines()
    col = lines[0].split(",").index("rudder_deg")
    shifted = [lines[0]]
    for line in lines[1:]:
        cells = line.split(",")
        cells[col] = repr(float(cells[col]) + 0.3)
        shifted.append(",".join(cells))
    panel = session.identify
    upload(panel.upload, "offset.csv", ("\n".join(shifted) + "\n").encode())
    panel.bias.value = True
    identify(session, ["N_|u|r"])
    resp = session.state.identification
    assert resp is not None, panel.text.content
    (record,) = resp.fit.records
    assert record.rudder_bias_deg == pytest.approx(0.3, abs=0.01)
    assert resp.estimates["N_|u|r"].scale == pytest.approx(TRUTH, rel=0.01)
    assert f"{record.rudder_bias_deg:+.3f}°" in panel.text.content and "Rudder bias" in panel.text.content


def test_cancel_stops_the_job_with_its_token(session: Session) -> None:
    """A long identification (a 600 s record, the parameters suggested: a sensitivity study of the record
    first, then the fit) cancelled once its job reports progress: the job ends cancelled, nothing is
    shown as an answer, and the tab is ready for the next one."""
    from shared_models.simulation import SimulationRequest

    req = SimulationRequest.model_validate(
        {
            "vessel": "naval_vessel",
            "duration_s": 600.0,
            "rudder": {"kind": "zigzag", "angle_deg": 20.0, "heading_deg": 20.0},
            "parameter_scale": {"N_|u|r": TRUTH},
        }
    )
    panel = session.identify
    upload(panel.upload, "zz20_600s.csv", session.worker.api.simulation_file(req, "csv"))
    assert panel.suggested.value  # the default: the sensitivity study chooses (the long part)
    running: list[ev.IdentificationProgress] = []
    ended: list[object] = []
    session.events.on(ev.IdentificationProgress, running.append)
    session.events.on(ev.IdentificationDone, ended.append)
    panel.run.value = True
    wait_for(session, lambda: bool(running) or bool(ended), timeout=400)
    assert running and not ended, panel.text.content  # a job, still running
    assert session.state.identification_job == running[0].job.job_id
    assert not panel.cancel.disabled and panel.progress.visible
    panel.cancel.value = True  # the button's callback: DELETE with the job's cancel token
    wait_for(session, lambda: bool(ended), timeout=400)
    assert panel.text.content.startswith("⚠ Identification cancelled"), panel.text.content
    assert session.state.identification is None and session.state.identification_job is None
    assert not panel.run.disabled and panel.cancel.disabled and not panel.progress.visible
    assert not any("Cancelling" in title for title, _ in session.notices.notifications)


def test_an_uploaded_record_chosen_without_a_file_says_so_beside_the_upload(session: Session) -> None:
    panel = session.identify
    panel.source.value = "An uploaded CSV"
    identify(session, ["N_|u|r"])
    assert panel.record_note.content == "⚠ **records.0.csv**: upload a CSV file first"
    assert session.state.identification is None and not panel.run.disabled
    assert session.notices.notifications[-1] == ("Check the controls", "Record CSV: upload a CSV file first")


def test_the_suggested_parameters_are_ticked_and_explained(session: Session) -> None:
    """Parameters null (the default): the sensitivity study of the record chooses; the answer ticks the
    chosen boxes (disabled while the suggestion is on), explains the choice in its folder, and the fit
    finds the one change the record has, every other chosen coefficient staying at its published value."""
    change_n_ur(session, 30.0)
    panel = session.identify
    assert panel.suggested.value
    ended: list[object] = []
    session.events.on(ev.IdentificationDone, ended.append)
    panel.run.value = True
    wait_for(session, lambda: bool(ended), timeout=400)
    resp = session.state.identification
    assert resp is not None and resp.selection is not None, panel.text.content
    chosen = resp.selection.parameters
    assert "N_|u|r" in chosen and set(resp.estimates) == set(chosen)
    assert {n for n, b in panel.boxes.items() if b.value} == set(chosen)
    assert all(b.disabled for b in panel.boxes.values())
    for name, est in resp.estimates.items():
        assert est.scale == pytest.approx(TRUTH if name == "N_|u|r" else 1.0, rel=0.01), name
    assert panel.why_folder.visible
    assert all(
        f"| {r.parameter.replace('|', chr(92) + '|')} |" in panel.why.content
        for r in resp.selection.ranking[:12]
    )
    assert "**Suggested by sensitivity:**" in panel.text.content
