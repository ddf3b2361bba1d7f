"""The worker: calls the backend, writes the answers into the :class:`~frontend.state.SessionState` and
announces them (:class:`~frontend.state.Events`). It never touches a GUI handle: drawing is the panels'.

Responsiveness: a run request only replaces the one waiting in a one-slot queue (a stale request is
replaced, never run); one thread takes it after a short debounce, asks the backend and writes the state.
A manoeuvre, the report and a sensitivity study each run on a thread of their own, one at a time. The
calls about stored studies are its base :class:`~frontend.stored_studies.StoredStudies`.
"""

from __future__ import annotations

import contextlib
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import replace

from frontend import jobs
from frontend.client import ApiError, RudderLabClient, cancel_token
from frontend.identifying import Identifying
from frontend.notices import Notices
from frontend.state import Events, SessionState, Settings, SettingsError, describe, run_from, to_request
from frontend.state import events as ev
from frontend.stored_studies import StoredStudies
from shared_models.linearization import LinearizationRequest
from shared_models.manoeuvres import ManoeuvreRequest, ReportRequest
from shared_models.sensitivity import SensitivityJob, SensitivityRequest
from shared_models.simulation import AutopilotCommand
from shared_models.uncertainty import UncertaintyJob, UncertaintyRequest

DEBOUNCE_S = 0.05  # coalesce a burst of slider updates (the browser sends one per ~50 ms)
RETRY_S = 2.0


class Worker(StoredStudies, Identifying):
    def __init__(
        self,
        api: RudderLabClient,
        state: SessionState,
        events: Events,
        notices: Notices,
        name: str = "rudderlab",
    ) -> None:
        self.api = api
        self.state = state
        self.events = events
        self.notices = notices
        self.name = name
        self.want_linear = False  # also run the linear model (the overlay)
        self._queue: queue.Queue[tuple[Settings, float]] = queue.Queue(maxsize=1)
        self._closed = threading.Event()
        self._manoeuvre_busy = threading.Lock()
        self._study_busy = threading.Lock()
        self._uncertainty_busy = threading.Lock()
        self._rrd_busy = threading.Lock()
        self._identify_busy = threading.Lock()
        self._loaded: Settings | None = None  # the settings of the last load()
        self._thread = threading.Thread(target=self._work, name=f"{name}-worker", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def close(self) -> None:
        self._closed.set()

    # --- the Run tab's simulation ----------------------------------------------------------------------

    def request_run(self, settings: Settings) -> None:
        """Queue ``settings``, replacing a request not yet started."""
        item = (settings, time.perf_counter())
        while True:
            try:
                self._queue.put_nowait(item)
                return
            except queue.Full:
                with contextlib.suppress(queue.Empty):
                    self._queue.get_nowait()

    def _work(self) -> None:
        while not self._closed.is_set():
            try:
                settings, t_request = self._queue.get(timeout=0.5)
            except queue.Empty:
                continue
            self._closed.wait(DEBOUNCE_S)
            with contextlib.suppress(queue.Empty):  # a newer change came during the debounce: run that one
                settings, t_request = self._queue.get_nowait()
            try:
                self._run(settings, t_request)
            except ApiError as err:
                if err.status is None:
                    self._unreachable(settings, str(err))
                else:
                    self.notices.failed(err)
            except Exception as err:  # the dashboard must never die with a tab open
                self.notices.failed(err)
            self.events.notify()

    def _unreachable(self, settings: Settings, message: str) -> None:
        self.notices.error(
            "Backend unreachable", f"{message}. Retrying every {RETRY_S:g} s; your last change is kept."
        )
        while not self._closed.is_set() and self._queue.empty():
            if self.api.health():
                self.notices.clear_error()
                self.notices.info("Backend is back", "Re-running your last change.", auto_close_seconds=3)
                self.request_run(settings)
                return
            self._closed.wait(RETRY_S)

    def _load_vessel(self, settings: Settings, keep: bool = False) -> Settings:
        """The vessel's detail into the state; the settings for it: the same command, the vessel's own
        speed, steering machine and parameters (a change of another ship's coefficient means nothing here).
        ``keep``: settings made for this vessel (a study's run, :meth:`load`) keep all of theirs.
        The "vessel" announcement makes the controls show exactly these settings."""
        detail = self.api.vessel(settings.vessel)
        if not keep:
            settings = replace(
                settings,
                speed_m_s=None,
                max_angle_deg=None,
                max_rate_deg_s=None,
                time_constant_s=None,
                edits=(),
            )
        with self.state.lock:
            self.state.detail = detail  # the compared runs stay: two ships can be compared
            self.state.settings = settings
        self.events.emit(ev.VesselLoaded(detail, settings))
        return settings

    def _run(self, settings: Settings, t_request: float) -> None:
        st = self.state
        self.events.emit(ev.Simulating())
        if st.detail is None or settings.vessel != st.detail.id:
            settings = self._load_vessel(settings, keep=settings is self._loaded)
        request = to_request(settings)
        result = self.api.simulate(request)
        linear_result = None
        if self.want_linear:
            linear_result = self.api.simulate(to_request(settings, model="linear"))
        lin_key = (settings.vessel, settings.speed_m_s, settings.edits)
        linearization = st.linearization
        if lin_key != st.lin_key:
            linearization = self.api.linearize(
                LinearizationRequest(
                    vessel=settings.vessel,
                    speed_m_s=settings.speed_m_s,
                    parameters=request.parameters,
                    parameter_scale=request.parameter_scale,
                )
            )
        if not self._queue.empty():
            return  # a newer change is waiting: do not show this stale result
        current = run_from(result.time_s, result.series.model_dump())
        with st.lock:
            st.settings = settings
            st.current = result
            st.current_request = request
            st.current_run = st.run_tab_run = current
            st.current_label = describe(settings)
            st.linear_run = (
                run_from(linear_result.time_s, linear_result.series.model_dump()) if linear_result else None
            )
            st.linearization = linearization
            st.lin_key = lin_key
            # a playing view starts the new run from the beginning; a paused one stays at its instant, so
            # a what-if change shows the new state there at once
            pb = st.playback
            pb.time_s = 0.0 if pb.playing else min(pb.time_s, current.end_s)
            st.runs_done += 1
            st.last_latency_ms = 1e3 * (time.perf_counter() - t_request)
        self.notices.clear_error()
        self.events.emit(ev.RunShown())

    # --- rudder-roll damping on and off ----------------------------------------------------------------

    def roll_damping_pair(self, read: Callable[[], Settings]) -> bool:
        """The same autopilot run with rudder-roll damping off and on, off the caller's thread; False
        (ignored) while a pair runs. ``read`` is called on that thread, so a bad control value is reported
        like a refusal. Announces RollDampingStarted, then RollDampingPair ([(settings, request, response)]
        off, then on) or RollDampingFailed (the notice's text), then RollDampingDone."""
        if not self._rrd_busy.acquire(blocking=False):
            return False
        threading.Thread(target=self._rrd, args=(read,), name=f"{self.name}-rrd", daemon=True).start()
        return True

    def _rrd(self, read: Callable[[], Settings]) -> None:
        try:
            settings = read()
            self.events.emit(ev.RollDampingStarted())
            pair = []
            cmd = settings.rudder()
            if not isinstance(cmd, AutopilotCommand):
                raise SettingsError("choose the autopilot to compare its roll damping", "rudder")
            for on in (False, True):
                damping = cmd.roll_damping.model_copy(update={"enabled": on})
                s = replace(settings, command=cmd.model_copy(update={"roll_damping": damping}))
                request = to_request(s)
                pair.append((s, request, self.api.simulate(request)))
            self.notices.clear_error()
            self.events.emit(ev.RollDampingPair(pair))
        except Exception as err:
            self.events.emit(
                ev.RollDampingFailed(self.notices.failed(err, refused="The roll-damping comparison failed"))
            )
        finally:
            self._rrd_busy.release()
            self.events.emit(ev.RollDampingDone())

    # --- manoeuvres ------------------------------------------------------------------------------------

    def manoeuvre(self, request: Callable[[], ManoeuvreRequest | ReportRequest], what: str) -> bool:
        """Run a manoeuvre, or the report (``what``), off the caller's thread; False (ignored) while one
        runs. ``request`` is built on that thread, so a bad control value is reported like a refusal."""
        if not self._manoeuvre_busy.acquire(blocking=False):
            return False
        threading.Thread(
            target=self._manoeuvre, args=(request, what), name=f"{self.name}-manoeuvre", daemon=True
        ).start()
        return True

    def _manoeuvre(self, request: Callable[[], ManoeuvreRequest | ReportRequest], what: str) -> None:
        try:
            self.events.emit(ev.ManoeuvreStarted(what))
            req = request()
            if isinstance(req, ReportRequest):
                rep = self.api.report(req)
                self.state.report = rep
                self.events.emit(ev.ReportShown(rep))
            else:
                resp = self.api.manoeuvre(req)
                self.state.manoeuvre = resp
                self.state.manoeuvre_request = req
                self.events.emit(ev.ManoeuvreShown(resp))
            self.notices.clear_error()
        except Exception as err:
            self.events.emit(ev.ManoeuvreFailed(self.notices.failed(err, refused="The manoeuvre failed")))
        finally:
            self._manoeuvre_busy.release()
            self.events.emit(ev.ManoeuvreDone())

    # --- downloads -------------------------------------------------------------------------------------

    def download(self, settings: Settings, fmt: str, filename: str) -> None:
        """The run of ``settings`` as the backend writes it (``fmt``: csv or mat), off the caller's thread;
        announced as Download (filename, bytes)."""

        def fetch() -> None:
            try:
                content = self.api.simulation_file(to_request(settings), fmt)
                self.events.emit(ev.Download(filename, content))
            except Exception as err:
                self.notices.failed(err, refused="The download failed")

        threading.Thread(target=fetch, name=f"{self.name}-download", daemon=True).start()

    # --- sensitivity -----------------------------------------------------------------------------------

    def study(self, request: Callable[[], SensitivityRequest]) -> bool:
        """Run a sensitivity study as a job, its progress announced; False (ignored) while one runs."""
        if not self._study_busy.acquire(blocking=False):
            return False
        threading.Thread(target=self._study, args=(request,), name=f"{self.name}-study", daemon=True).start()
        return True

    def cancel_study(self) -> None:
        """Cancel this tab's running sensitivity job, with the cancel token its 202 gave."""
        job, token = self.state.study_job, self.state.study_job_token
        if job is not None:
            jobs.cancel(
                lambda: self.api.cancel_sensitivity(job, token), self.notices, "Cancelling the study failed"
            )

    def _study(self, request: Callable[[], SensitivityRequest]) -> None:
        st = self.state

        def seen(job: SensitivityJob) -> None:
            st.study_job = job.job_id
            st.study_progress.append(job.progress)
            self.events.emit(ev.SensitivityProgress(job))

        try:
            req = request()
            st.study_progress = []
            self.events.emit(ev.SensitivityStarted())
            answer = self.api.sensitivity(req)
            if isinstance(answer, SensitivityJob):  # the 202 that started it: the only one with its token
                st.study_job_token = cancel_token(answer)
            answer = jobs.follow(  # while it runs, only the rows not seen yet
                answer,
                SensitivityJob,
                lambda j: self.api.sensitivity_job(j.job_id, rows_from=j.rows_total),
                seen,
                self._closed,
            )
            if isinstance(answer, SensitivityJob):  # finished: fetch every row once
                answer = self.api.sensitivity_job(answer.job_id)
                st.study_progress.append(answer.progress)
                if answer.status != "done":
                    self.events.emit(ev.SensitivityFailed(jobs.ended("Study", answer)))
                    return
            st.study = answer  # before the bars appear, so a click at once finds them
            self.events.emit(ev.SensitivityAnswer(answer))
        except Exception as err:
            self.events.emit(ev.SensitivityFailed(self.notices.failed(err, refused="The study failed")))
        finally:
            st.study_job = st.study_job_token = None
            self._study_busy.release()
            self.events.emit(ev.SensitivityDone())

    # --- uncertainty -----------------------------------------------------------------------------------

    def uncertainty(self, request: Callable[[], UncertaintyRequest]) -> bool:
        """Run a Monte Carlo study off the caller's thread: answered at once when small, else a job whose
        progress is announced (UncertaintyProgress); False (ignored) while one runs. Announces
        UncertaintyStarted, then UncertaintyAnswer or UncertaintyFailed (the text), then UncertaintyDone."""
        if not self._uncertainty_busy.acquire(blocking=False):
            return False
        threading.Thread(
            target=self._uncertainty, args=(request,), name=f"{self.name}-uncertainty", daemon=True
        ).start()
        return True

    def cancel_uncertainty(self) -> None:
        """Cancel this tab's running Monte Carlo job, with the cancel token its 202 gave."""
        job, token = self.state.uncertainty_job, self.state.uncertainty_job_token
        if job is not None:
            jobs.cancel(
                lambda: self.api.cancel_uncertainty(job, token), self.notices, "Cancelling the study failed"
            )

    def _uncertainty(self, request: Callable[[], UncertaintyRequest]) -> None:
        st = self.state

        def keep_token(token: str | None) -> None:
            st.uncertainty_job_token = token

        def seen(job: UncertaintyJob) -> None:
            st.uncertainty_job = job.job_id
            st.uncertainty_progress.append(job.progress)
            self.events.emit(ev.UncertaintyProgress(job))

        try:
            req = request()
            st.uncertainty_progress = []
            self.events.emit(ev.UncertaintyStarted())
            answer, failure = jobs.result_of(
                self.api.uncertainty(req),
                UncertaintyJob,
                lambda j: self.api.uncertainty_job(j.job_id),
                seen,
                self._closed,
                keep_token,
                st.uncertainty_progress,
                "Study",
            )
            if answer is None:
                self.events.emit(ev.UncertaintyFailed(failure or "Study failed"))
                return
            with st.lock:
                st.uncertainty, st.uncertainty_request = answer, req
            self.notices.clear_error()
            self.events.emit(ev.UncertaintyAnswer(answer))
        except Exception as err:
            self.events.emit(
                ev.UncertaintyFailed(self.notices.failed(err, refused="The uncertainty study failed"))
            )
        finally:
            st.uncertainty_job = st.uncertainty_job_token = None
            self._uncertainty_busy.release()
            self.events.emit(ev.UncertaintyDone())

    def load(self, settings: Settings) -> None:
        """Make ``settings`` the Run tab's (a what-if from elsewhere) and run them."""
        with self.state.lock:
            self.state.settings = replace(settings)
        self._loaded = settings  # made for its vessel: a vessel loaded for it keeps them whole
        self.request_run(settings)
