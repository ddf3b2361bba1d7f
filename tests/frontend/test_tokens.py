"""Tokens in the dashboard (issue 24), headless against the real backend: a tab keeps the delete token of
every study it stored and the cancel token of every job it started, in its session only; it sends them as
``Authorization: Bearer`` on its Delete and Cancel, and offers Delete for its own studies only.

:class:`Recorder` sits between the dashboard's client and the real backend, which issues and checks the
tokens itself (401 without one, 403 with another), and records every request the dashboard sends, so the
tests read the header it sent and the tokens the backend issued."""

from __future__ import annotations

import threading
import uuid
from collections.abc import Iterator

import httpx
import pytest
import viser

from frontend.client import ApiError, RudderLabClient, cancel_token, delete_token
from frontend.panels.studies import NONE_OWN, OWN_NOTE
from frontend.session import Session
from shared_models.sensitivity import SensitivityJob, SensitivityRequest
from shared_models.studies import StudyRequest, StudyRunIn
from shared_models.uncertainty import UncertaintyJob
from tests.frontend.test_session import wait_for

STEP = {"vessel": "naval_vessel", "rudder": {"kind": "step", "angle_deg": 10}}
CREATED = {"/api/v1/studies": ("delete_token", "id"), "/api/v1/sensitivity": ("cancel_token", "job_id")}
CREATED["/api/v1/uncertainty"] = ("cancel_token", "job_id")


class TokenContract(httpx.BaseTransport):
    """The real backend; ``requests``: every request sent, in order; ``issued``: resource path -> the token
    the backend gave for it (from its 201/202 answers)."""

    def __init__(self) -> None:
        self.inner = httpx.HTTPTransport()
        self.issued: dict[str, str] = {}
        self.requests: list[httpx.Request] = []
        self._lock = threading.Lock()

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        path = request.url.path
        with self._lock:
            self.requests.append(request)
        resp = self.inner.handle_request(request)
        if request.method != "POST" or path not in CREATED or resp.status_code not in (201, 202):
            return resp
        resp.read()
        body = resp.json()
        name, key = CREATED[path]
        assert isinstance(body.get(name), str), f"the backend issued no {name}"
        with self._lock:
            self.issued[f"{path}/{body[key]}"] = body[name]
        return resp

    def sent(self, method: str, path: str) -> list[httpx.Request]:
        with self._lock:
            return [r for r in self.requests if r.method == method and r.url.path == f"/api/v1{path}"]

    def close(self) -> None:
        self.inner.close()


class Tab:
    """A headless tab: its session on a server of its own, and every message sent towards its page."""

    def __init__(self, api: RudderLabClient) -> None:
        self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        self.messages: list[str] = []
        # viser calls a serializer's filter with every message queued for the page: a record of them all
        self.server._websock_server.get_message_serializer(lambda m: bool(self.messages.append(repr(m))))
        self.session = Session(self.server, api, api.vessels(), dashboard_url="http://127.0.0.1:8080")
        wait_for(self.session, lambda: self.session.state.runs_done >= 1)

    def close(self) -> None:
        self.session.close()
        self.server.stop()


def assert_no_token_shown(tab: Tab, tokens: list[str]) -> None:
    """No token in any message towards the tab's page, nor in a toast (a headless server shows none: the
    session keeps them) or the status line."""
    shown = [
        *tab.messages,
        *(f"{t} {b}" for t, b in tab.session.notices.notifications),
        tab.session.status.content,
    ]
    assert tab.messages and tokens
    assert not [m for m in shown if any(t in m for t in tokens)]


@pytest.fixture
def contract() -> Iterator[TokenContract]:
    t = TokenContract()
    yield t
    t.close()


@pytest.fixture
def api(api_url: str, contract: TokenContract) -> Iterator[RudderLabClient]:
    """One client for every tab, as the dashboard has."""
    client = RudderLabClient(api_url, transport=contract)
    yield client
    client.close()


@pytest.fixture
def tabs(api: RudderLabClient) -> Iterator[list[Tab]]:
    opened: list[Tab] = []
    yield opened
    for t in opened:
        t.close()


def unique_study(title: str) -> StudyRequest:
    return StudyRequest(title=f"{title} {uuid.uuid4().hex[:8]}", runs=[StudyRunIn(label="10°", request=STEP)])


def test_the_client_sends_the_token_it_was_given(api: RudderLabClient, contract: TokenContract) -> None:
    study = api.create_study(unique_study("client tokens"))
    token = delete_token(study)
    assert token is not None and "delete_token" not in repr(study)  # never logged with the study
    again = api.create_study(
        StudyRequest.model_validate(  # the same study: 200, no token a second time
            {"title": study.title, "runs": [{"label": "10°", "request": STEP}]}
        )
    )
    assert again.id == study.id and delete_token(again) is None
    with pytest.raises(ApiError) as missing:
        api.delete_study(study.id, None)
    with pytest.raises(ApiError) as wrong:
        api.delete_study(study.id, "not-" + token)
    assert (missing.value.status, wrong.value.status) == (401, 403)
    assert "authorization" not in contract.sent("DELETE", f"/studies/{study.id}")[0].headers
    api.study(study.id)  # still there
    api.delete_study(study.id, token)
    assert contract.sent("DELETE", f"/studies/{study.id}")[-1].headers["authorization"] == f"Bearer {token}"
    with pytest.raises(ApiError) as gone:
        api.study(study.id)
    assert gone.value.status == 404
    job = api.sensitivity(SensitivityRequest(vessel="naval_vessel", changes_percent=[-50, 50], mode="job"))
    assert isinstance(job, SensitivityJob) and cancel_token(job) is not None
    with pytest.raises(ApiError) as refused:
        api.cancel_sensitivity(job.job_id)
    assert refused.value.status == 401
    assert api.cancel_sensitivity(job.job_id, cancel_token(job)).status in ("cancelled", "done")
    assert cancel_token(api.sensitivity_job(job.job_id)) is None  # only the 202 carries it


def test_a_tab_deletes_the_studies_it_saved_and_only_those(
    api: RudderLabClient, contract: TokenContract, tabs: list[Tab]
) -> None:
    tabs.extend([Tab(api), Tab(api)])
    a, b = tabs[0].session, tabs[1].session
    pa, pb = a.studies, b.studies
    assert pa.own.options == (NONE_OWN,) and pa.delete.disabled
    assert any(OWN_NOTE in m for m in tabs[0].messages)  # the tab says who may delete the others
    # a study stored elsewhere (another client: its creator holds its token, no tab here does)
    elsewhere = api.create_study(unique_study("made elsewhere"))
    # tab A saves what it shows
    title = f"tokens {uuid.uuid4().hex[:8]}"
    pa.title.value = title
    pa.save.value = True
    wait_for(a, lambda: bool(pa.saved) and not pa.save.disabled, poll=True)
    mine = pa.saved[-1]
    token = a.state.delete_tokens.get(mine.id)
    assert token is not None and list(a.state.delete_tokens) == [mine.id]
    assert pa.own.options == (f"{title} · {mine.id}",) and pa.own.value == pa.own.options[0]
    assert not pa.delete.disabled
    wait_for(a, lambda: any(elsewhere.id in o for o in pa.recent.options), poll=True)
    assert all(elsewhere.id not in o for o in pa.own.options)  # listed, to open; not to delete
    # tab B saves the very same study: it was stored before (200), so B gets no token and no Delete
    pb.title.value = title
    pb.save.value = True
    wait_for(b, lambda: bool(pb.saved) and not pb.save.disabled, poll=True)
    assert pb.saved[-1].id == mine.id
    assert b.state.delete_tokens == {} and pb.own.options == (NONE_OWN,) and pb.delete.disabled
    assert "only its creator or the admin can delete it" in b.notices.notifications[-1][1]
    # even asked directly, B sends nothing: it holds no token
    before = len(contract.sent("DELETE", f"/studies/{mine.id}"))
    b.worker.delete_study(mine.id)
    assert len(contract.sent("DELETE", f"/studies/{mine.id}")) == before
    assert b.notices.notifications[-1][0] == "Not deletable here"
    # A deletes its own, after confirming
    pa.delete.value = True
    assert pa.confirm is not None and pa.keep is not None
    pa.keep.value = True  # "Keep it": nothing sent
    assert pa.confirm is None and len(contract.sent("DELETE", f"/studies/{mine.id}")) == before
    pa.delete.value = True
    assert pa.confirm is not None
    pa.confirm.value = True
    wait_for(a, lambda: mine.id not in pa.own_titles or not pa.delete.disabled, poll=True)  # done or refused
    assert a.notices.notifications[-1][0] == "Study deleted", a.notices.notifications[-1]
    assert contract.sent("DELETE", f"/studies/{mine.id}")[-1].headers["authorization"] == f"Bearer {token}"
    with pytest.raises(ApiError) as gone:
        api.study(mine.id)
    assert gone.value.status == 404
    assert a.state.delete_tokens == {} and pa.own.options == (NONE_OWN,) and pa.delete.disabled
    assert pa.link.content == f"_Study `{mine.id}` deleted._"
    api.study(elsewhere.id)  # the other study is untouched
    # no token ever went towards either tab's page
    secrets_issued = list(contract.issued.values())
    assert token in secrets_issued and len(secrets_issued) >= 2
    for tab in tabs:
        assert_no_token_shown(tab, secrets_issued)


def test_a_refused_delete_is_said_and_the_study_stays(api: RudderLabClient, tabs: list[Tab]) -> None:
    tabs.append(Tab(api))
    a = tabs[0].session
    pa = a.studies
    pa.title.value = f"refused {uuid.uuid4().hex[:8]}"
    pa.save.value = True
    wait_for(a, lambda: bool(a.state.delete_tokens) and not pa.delete.disabled, poll=True)
    sid = next(iter(a.state.delete_tokens))
    a.state.delete_tokens[sid] = "a-token-the-backend-never-issued"
    pa.delete.value = True
    assert pa.confirm is not None
    pa.confirm.value = True
    wait_for(a, lambda: a.notices.notifications[-1][0] == "Deleting the study failed", poll=True)
    assert "only its creator or the admin can delete it" in a.notices.notifications[-1][1]
    assert "403" in a.notices.notifications[-1][1]
    wait_for(a, lambda: not pa.delete.disabled, poll=True)  # it may be tried again
    assert api.study(sid).id == sid and sid in pa.own_titles


def test_cancel_buttons_send_the_tokens_of_the_jobs_this_tab_started(
    api: RudderLabClient, contract: TokenContract, tabs: list[Tab]
) -> None:
    tabs.extend([Tab(api), Tab(api)])
    a, b = tabs[0].session, tabs[1].session
    st, sp, u = a.state, a.sensitivity, a.uncertainty
    # a sensitivity study (always a job): its token kept while it runs, sent by Cancel
    sp.run.value = True
    wait_for(a, lambda: st.study_job is not None and st.study_job_token is not None, timeout=400, poll=True)
    job, token = st.study_job, st.study_job_token
    assert b.state.study_job is None and b.state.study_job_token is None  # the other tab has none
    sp.cancel.value = True
    wait_for(a, lambda: not sp.run.disabled, timeout=400)
    assert contract.sent("DELETE", f"/sensitivity/{job}")[-1].headers["authorization"] == f"Bearer {token}"
    assert "cancelled" in sp.text.content and st.study is None
    assert st.study_job is None and st.study_job_token is None
    # a large Monte Carlo study (a job): a refused token is said and the job runs on; its own cancels it
    u.target.value = "The Manoeuvres tab's manoeuvre"
    u.samples.value = 5000
    u.run.value = True
    wait_for(a, lambda: st.uncertainty_job is not None and st.uncertainty_job_token is not None, timeout=400)
    job, token = st.uncertainty_job, st.uncertainty_job_token
    assert isinstance(job, str) and isinstance(token, str)
    st.uncertainty_job_token = "a-token-the-backend-never-issued"
    u.cancel.value = True
    assert a.notices.notifications[-1][0] == "Cancelling the study failed"
    assert "neither its creator's nor the admin's" in a.notices.notifications[-1][1]  # the 403's reason
    assert api.uncertainty_job(job).status in ("queued", "running") and u.run.disabled
    st.uncertainty_job_token = token
    u.cancel.value = True
    wait_for(a, lambda: not u.run.disabled, timeout=400)
    assert contract.sent("DELETE", f"/uncertainty/{job}")[-1].headers["authorization"] == f"Bearer {token}"
    assert "cancelled" in u.text.content and st.uncertainty is None
    assert st.uncertainty_job is None and st.uncertainty_job_token is None
    assert isinstance(api.uncertainty_job(job), UncertaintyJob)
    for tab in tabs:
        assert_no_token_shown(tab, list(contract.issued.values()))
