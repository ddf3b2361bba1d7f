"""The worker's calls for the Identify tab: fit a ship to trial records (``POST /identifications``, as a
job with progress and cancel), the Run tab's run as the service's own CSV (a record a student has without
a file), and the detail of the base ship picked. Each runs off the caller's thread and announces its
answer; never touches a GUI handle. A part of :class:`frontend.worker.Worker` (its base), which gives the
client, state, bus, notices, name and the closing flag."""

from __future__ import annotations

import threading
from collections.abc import Callable

from pydantic import ValidationError

from frontend import jobs
from frontend.client import ApiError, RudderLabClient
from frontend.notices import Notices
from frontend.state import SessionState, Settings, SettingsError, to_request
from frontend.state import events as ev
from shared_models.identification import IdentificationJob, IdentificationRequest


def field_errors(err: Exception) -> tuple[tuple[str, str], ...]:
    """(request field, message) of each refusal ``err`` holds: the backend's 4xx, a request pydantic
    refused before it was sent, a control without a value (no file uploaded)."""
    if isinstance(err, ApiError):
        return tuple((e["field"], e["message"]) for e in err.errors)
    if isinstance(err, ValidationError):
        return tuple((".".join(str(x) for x in e["loc"]), e["msg"]) for e in err.errors())
    if isinstance(err, SettingsError):
        return ((err.field, str(err)),)
    return ()


class Identifying:
    api: RudderLabClient
    state: SessionState
    events: ev.Events
    notices: Notices
    name: str
    _closed: threading.Event
    _identify_busy: threading.Lock

    def run_csv(self, settings: Settings) -> str:
        """The run of ``settings`` as the service's CSV download writes it (a record as it is). Blocking:
        call it off the GUI thread (the request builder of :meth:`identify` runs on the worker's)."""
        return self.api.simulation_file(to_request(settings), "csv").decode("utf-8")

    def identify_base(self, vessel_id: str) -> None:
        """The detail of ``vessel_id`` (the base ship picked), off the caller's thread; announced as
        IdentificationBase."""

        def fetch() -> None:
            try:
                self.events.emit(ev.IdentificationBase(self.api.vessel(vessel_id)))
            except Exception as err:
                self.notices.failed(err, refused="Loading the base ship failed")

        threading.Thread(target=fetch, name=f"{self.name}-identify-base", daemon=True).start()

    def identify(self, request: Callable[[], IdentificationRequest]) -> bool:
        """Fit off the caller's thread (``request`` is built there: it may fetch the Run tab's run); a job's
        progress is announced (IdentificationProgress); False (ignored) while one runs. Announces
        IdentificationStarted, then IdentificationAnswer or IdentificationFailed, then
        IdentificationDone."""
        if not self._identify_busy.acquire(blocking=False):
            return False
        threading.Thread(
            target=self._identify, args=(request,), name=f"{self.name}-identify", daemon=True
        ).start()
        return True

    def cancel_identification(self) -> None:
        """Cancel this tab's running identification job, with the cancel token its 202 gave."""
        job, token = self.state.identification_job, self.state.identification_job_token
        if job is not None:
            jobs.cancel(
                lambda: self.api.cancel_identification(job, token),
                self.notices,
                "Cancelling the identification failed",
            )

    def _identify(self, request: Callable[[], IdentificationRequest]) -> None:
        st = self.state

        def keep_token(token: str | None) -> None:
            st.identification_job_token = token

        def seen(job: IdentificationJob) -> None:
            st.identification_job = job.job_id
            st.identification_progress.append(job.progress)
            self.events.emit(ev.IdentificationProgress(job))

        try:
            st.identification_progress = []
            self.events.emit(ev.IdentificationStarted())
            req = request()
            answer, failure = jobs.result_of(
                self.api.identify(req),
                IdentificationJob,
                lambda j: self.api.identification_job(j.job_id),
                seen,
                self._closed,
                keep_token,
                st.identification_progress,
                "Identification",
            )
            if answer is None:
                self.events.emit(ev.IdentificationFailed(failure or "Identification failed"))
                return
            with st.lock:
                st.identification, st.identification_request = answer, req
            self.notices.clear_error()
            self.events.emit(ev.IdentificationAnswer(answer, req))
        except Exception as err:
            body = self.notices.failed(err, refused="The identification was refused")
            self.events.emit(ev.IdentificationFailed(body, field_errors(err)))
        finally:
            st.identification_job = st.identification_job_token = None
            self._identify_busy.release()
            self.events.emit(ev.IdentificationDone())
