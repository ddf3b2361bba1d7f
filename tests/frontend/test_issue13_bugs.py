"""The bugs students saw (issue 13), each driven through the GUI handles against the real backend."""

from __future__ import annotations

import httpx
import pytest

from frontend.figures import linear as linear_figures
from frontend.session import Session
from shared_models.linearization import LinearizationResponse
from tests.frontend.test_session import session, wait_for

__all__ = ["session"]


def linearize(client: httpx.Client, body: dict[str, object]) -> LinearizationResponse:
    resp = client.post("/linearizations", json=body)
    assert resp.status_code == 200, resp.text
    return LinearizationResponse.model_validate_json(resp.content)


def test_vessel_switch_keeps_the_controls_and_the_run_in_agreement(session: Session) -> None:
    """A switch used to run a 10° step of 150 s while the controls still showed the zig-zag; the next
    unrelated change then ran the old command."""
    c, st = session.controls, session.state
    c.kind.value = "zigzag"
    c.angle.value = 20.0
    c.duration.value = 300.0
    wait_for(session, lambda: st.settings.kind == "zigzag" and st.settings.duration_s == 300.0)
    c.vessel.value = "container_rpmm"
    wait_for(session, lambda: st.current is not None and st.current.vessel == "container_rpmm")

    def agree() -> None:
        s = st.settings
        assert (s.kind, s.angle_deg, s.duration_s) == (c.kind.value, c.angle.value, c.duration.value)
        assert st.current is not None and st.current.time_s[-1] == pytest.approx(float(c.duration.value))
        assert c.heading.visible and not c.period.visible  # the fields of the command shown

    agree()
    runs = st.runs_done
    c.heading.value = 15.0  # an unrelated change: runs what the controls show
    wait_for(session, lambda: st.runs_done > runs)
    agree()
    assert st.settings.heading_deg == 15.0


def test_linear_summary_names_a_roll_instability_as_such(client: httpx.Client) -> None:
    """A negative GM (loll) is a roll instability, not a course instability; a course-unstable ship's
    positive eigenvalue lives in sway-yaw."""
    loll = linear_figures.summary(linearize(client, {"vessel": "naval_vessel", "parameters": {"GM": -0.3}}))
    assert "roll unstable" in loll and "course unstable" not in loll
    container = linear_figures.summary(linearize(client, {"vessel": "container_rpmm"}))
    assert "course unstable" in container and "roll unstable" not in container
    stable = linear_figures.summary(linearize(client, {"vessel": "naval_vessel"}))
    assert "unstable" not in stable


def test_sensitivity_and_linear_texts_say_what_they_are(client: httpx.Client) -> None:
    lin = linearize(client, {"vessel": "naval_vessel"})
    text = linear_figures.summary(lin)
    assert lin.comparison is not None
    assert "numeric vs analytic" not in text and "analytic vs numeric" not in text
    assert "Jacobian" in text and "relative difference" in text
