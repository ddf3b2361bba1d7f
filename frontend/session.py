"""One browser tab's dashboard: its GUI, scene, state and the threads that keep it live.

Responsiveness: GUI callbacks only put the latest settings into a one-slot queue (a stale request is
replaced, never run); one worker thread calls the backend and then assigns plot data in one
``atomic()`` block; an animation thread moves the ship at ~30 Hz from the cached trajectory. Each tab has
its own Session, so one student's changes never move another's view.
"""

from __future__ import annotations

import contextlib
import math
import queue
import threading
import time
from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import viser
from pydantic import ValidationError

from frontend.client import ApiError, RudderLabClient
from frontend.panels import controls as controls_panel
from frontend.panels import linear as linear_panel
from frontend.panels import manoeuvres as manoeuvres_panel
from frontend.panels import parameters as parameters_panel
from frontend.panels import sensitivity as sensitivity_panel
from frontend.panels.plots import Plots, Run, run_from, stride
from frontend.scene import ShipScene
from frontend.state import ParameterEdit, Playback, Settings, SettingsError, to_request
from shared_models import VesselDetail, VesselSummary
from shared_models.linearization import LinearizationRequest, LinearizationResponse
from shared_models.manoeuvres import ManoeuvreResponse, ReportRequest, ReportResponse
from shared_models.sensitivity import SensitivityJob, SensitivityResponse
from shared_models.simulation import SimulationResponse

DEBOUNCE_S = 0.05  # coalesce a burst of slider updates (the browser sends one per ~50 ms)
FRAME_S = 1 / 30
MARKER_EVERY_S = 0.5  # plot markers: each update re-sends every plot's data
READOUT_EVERY_S = 0.1  # text readout and scrubber: a React re-render of the panel each time
RETRY_S = 2.0


def error_text(err: Exception) -> str:
    if isinstance(err, ValidationError):
        return "; ".join(f"{'.'.join(str(x) for x in e['loc'])}: {e['msg']}" for e in err.errors()[:3])
    return str(err)


class Session:
    def __init__(
        self,
        client: viser.ClientHandle | viser.ViserServer,
        api: RudderLabClient,
        vessels: list[VesselSummary],
    ) -> None:
        self.client = client
        self.api = api
        self.vessels = {v.id: v for v in vessels}
        first = (
            "naval_vessel" if "naval_vessel" in self.vessels or not self.vessels else next(iter(self.vessels))
        )
        self.settings = Settings(vessel=first)
        self.detail: VesselDetail | None = None
        self.current: SimulationResponse | None = None
        self.current_run: Run | None = None
        self.linear_run: Run | None = None
        self.baseline: Run | None = None
        self.baseline_label = ""
        self.linearization: LinearizationResponse | None = None
        self._lin_key: tuple[object, ...] | None = None
        self.playback = Playback()
        self.runs_done = 0
        self.frames = 0  # scene updates sent by the animation thread (the e2e test reports the rate)
        self.last_latency_ms: float | None = None
        self._queue: queue.Queue[tuple[Settings, float]] = queue.Queue(maxsize=1)
        self._closed = threading.Event()
        self._lock = threading.Lock()
        self._error_note: viser.NotificationHandle | None = None
        self._quiet = threading.local()
        self.notifications: list[tuple[str, str]] = []  # (title, body), newest last, for the tests
        self.changed = threading.Condition()  # notified after every finished run or error (tests wait on it)
        self.client_id = int(getattr(client, "client_id", 0))

        gui = client.gui
        client.gui.configure_theme(control_width="large", show_share_button=False, dark_mode=False)
        gui.add_markdown("## RudderLab\nShip manoeuvring: heel, turn and roll. δ > 0 turns to **port**.")
        self.status = gui.add_markdown("_Starting…_")
        self.readout = gui.add_markdown("")
        with gui.add_folder("Playback"):
            self.play = gui.add_button("Pause", icon=viser.Icon.PLAYER_PAUSE)
            self.speed = gui.add_slider(
                "Speed ×", min=1.0, max=50.0, step=1.0, initial_value=self.playback.speed
            )
            self.scrub = gui.add_slider("Time (s)", min=0.0, max=150.0, step=0.1, initial_value=0.0)
            self.follow = gui.add_checkbox("Camera follows ship", initial_value=True)
        tabs = gui.add_tab_group()
        with tabs.add_tab("Run", viser.Icon.ADJUSTMENTS):
            self.controls = controls_panel.build(gui, list(self.vessels) or [first], self.settings)
            self.params = parameters_panel.build(gui)
        with tabs.add_tab("Plots", viser.Icon.CHART_LINE):
            self.plots = Plots(gui)
        with tabs.add_tab("Linear model", viser.Icon.MATH_FUNCTION):
            self.linear = linear_panel.build(gui)
        with tabs.add_tab("Manoeuvres", viser.Icon.ROUTE):
            self.manoeuvres = manoeuvres_panel.build(gui)
        self.manoeuvre: ManoeuvreResponse | None = None
        self.report: ReportResponse | None = None
        self._manoeuvre_busy = threading.Lock()
        with tabs.add_tab("Sensitivity", viser.Icon.CHART_BAR):
            self.sensitivity = sensitivity_panel.build(gui)
        self.study: SensitivityResponse | None = None
        self.study_progress: list[float] = []  # progress values seen while the last study ran (tests)
        self._study_bars: list[tuple[str, list[float]]] = []
        self._study_job: str | None = None
        self._study_busy = threading.Lock()
        self.scene = ShipScene(client)
        self._wire()
        self._worker = threading.Thread(
            target=self._work, name=f"rudderlab-worker-{self.client_id}", daemon=True
        )
        self._animator = threading.Thread(
            target=self._animate, name=f"rudderlab-anim-{self.client_id}", daemon=True
        )
        self._worker.start()
        self._animator.start()
        self.request_run(self.settings)

    # --- wiring ---------------------------------------------------------------------------------------

    def _wire(self) -> None:
        c = self.controls

        def on_change(event: viser.GuiEvent) -> None:
            if self._is_quiet():  # a value the session set itself, not the user's change
                return
            self.controls.show_fields_for(c.kind.value)
            self.request_run(self._read())

        for handle in c.inputs():
            handle.on_update(on_change)

        @c.vessel.on_update
        def _(event: viser.GuiEvent) -> None:
            if self._is_quiet():
                return
            self.request_run(Settings(vessel=c.vessel.value))

        @c.pin.on_click
        def _(_: viser.GuiEvent) -> None:
            with self._lock:
                if self.current_run is None:
                    return
                self.baseline = self.current_run
                self.baseline_label = self._describe(self.settings)
            c.clear_pin.disabled = False
            self._refresh_plots()

        @c.clear_pin.on_click
        def _(_: viser.GuiEvent) -> None:
            with self._lock:
                self.baseline = None
            c.clear_pin.disabled = True
            self._refresh_plots()

        p = self.params

        @p.choice.on_update
        def _(event: viser.GuiEvent) -> None:
            if self._is_quiet() or not p.params:
                return
            edit = dict(self.settings.edits).get(p.selected().name, ParameterEdit())
            with self._quietly():
                p.percent.value = edit.percent if edit.absolute is None else 0.0
                p.absolute.value = edit.absolute if edit.absolute is not None else p.selected().value
            p.show(self.settings)

        @p.percent.on_update
        def _(event: viser.GuiEvent) -> None:
            if self._is_quiet() or not p.params:
                return
            self.settings = self.settings.with_edit(
                p.selected().name, ParameterEdit(percent=float(p.percent.value))
            )
            p.show(self.settings)
            self.request_run(self._read())

        @p.apply_absolute.on_click
        def _(_: viser.GuiEvent) -> None:
            if not p.params:
                return
            self.settings = self.settings.with_edit(
                p.selected().name, ParameterEdit(absolute=float(p.absolute.value))
            )
            with self._quietly():
                p.percent.value = 0.0
            p.show(self.settings)
            self.request_run(self._read())

        @p.reset_one.on_click
        def _(_: viser.GuiEvent) -> None:
            if not p.params:
                return
            self.settings = self.settings.with_edit(p.selected().name, None)
            with self._quietly():
                p.percent.value = 0.0
                p.absolute.value = p.selected().value
            p.show(self.settings)
            self.request_run(self._read())

        @p.reset_all.on_click
        def _(_: viser.GuiEvent) -> None:
            self.settings = replace(self.settings, edits=())
            with self._quietly():
                p.percent.value = 0.0
                if p.params:
                    p.absolute.value = p.selected().value
            if p.params:
                p.show(self.settings)
            self.request_run(self._read())

        m = self.manoeuvres

        @m.kind.on_update
        def _(_: viser.GuiEvent) -> None:
            m.show_fields_for(m.selected_kind(), self._steering_defaults()[0])

        @m.run.on_click
        def _(_: viser.GuiEvent) -> None:
            self._start_manoeuvre(report=False)

        @m.report.on_click
        def _(_: viser.GuiEvent) -> None:
            self._start_manoeuvre(report=True)

        sp = self.sensitivity

        @sp.run.on_click
        def _(_: viser.GuiEvent) -> None:
            self._start_study()

        @sp.cancel.on_click
        def _(_: viser.GuiEvent) -> None:
            job = self._study_job
            if job is not None:
                with contextlib.suppress(ApiError):
                    self.api.cancel_sensitivity(job)

        @sp.test.on_update
        def _(_: viser.GuiEvent) -> None:
            if self.study is not None:
                self._study_bars = sensitivity_panel.bar_layout(self.study, sp.selected_test(), len(sp.bars))
                sp.show(self.study, sp.selected_test())

        for i, group in enumerate(sp.bars):

            def clicked(event: viser.GuiEvent, i: int = i) -> None:
                self._load_bar(i, str(sp.bars[i].value))

            group.on_click(clicked)

        @self.play.on_click
        def _(_: viser.GuiEvent) -> None:
            pb = self.playback
            if not pb.playing and self.current_run is not None and pb.time_s >= self.current_run.time_s[-1]:
                pb.time_s = 0.0  # play again from the start
            pb.playing = not pb.playing
            self._show_play_state()

        @self.speed.on_update
        def _(_: viser.GuiEvent) -> None:
            self.playback.speed = float(self.speed.value)

        @self.scrub.on_update
        def _(event: viser.GuiEvent) -> None:
            if self._is_quiet():
                return
            self.playback.time_s = float(self.scrub.value)
            self.playback.playing = False
            self._show_play_state()
            self._draw_frame(markers=True)

        @self.follow.on_update
        def _(_: viser.GuiEvent) -> None:
            self.playback.follow = bool(self.follow.value)

    def _is_quiet(self) -> bool:
        return bool(getattr(self._quiet, "on", False))

    @contextlib.contextmanager
    def _quietly(self) -> Iterator[None]:
        """Values set inside are the session's own: their callbacks must not re-run anything."""
        before = self._is_quiet()
        self._quiet.on = True
        try:
            yield
        finally:
            self._quiet.on = before

    def _show_play_state(self) -> None:
        playing = self.playback.playing
        self.play.label = "Pause" if playing else "Play"
        self.play.icon = viser.Icon.PLAYER_PAUSE if playing else viser.Icon.PLAYER_PLAY

    def _read(self) -> Settings:
        steering = self._steering_defaults()
        nominal = self.detail.nominal_speed_m_s if self.detail else 8.0
        return self.controls.read(self.settings, nominal, steering)

    def _steering_defaults(self) -> tuple[float, float, float]:
        if self.detail is None:
            return (math.nan, math.nan, math.nan)
        s = self.detail.steering
        return (s.max_angle_deg, s.max_rate_deg_s, s.time_constant_s)

    @staticmethod
    def _describe(s: Settings) -> str:
        edits = ", ".join(
            f"{n} {e.percent:+.0f}%" if e.absolute is None else f"{n}={e.absolute:g}" for n, e in s.edits
        )
        return f"{s.vessel}, {s.kind} {s.angle_deg:g}°" + (f", {edits}" if edits else "")

    # --- requests -------------------------------------------------------------------------------------

    def request_run(self, settings: Settings) -> None:
        """Queue ``settings`` for the worker, replacing a request not yet started."""
        item = (settings, time.perf_counter())
        while True:
            try:
                self._queue.put_nowait(item)
                return
            except queue.Full:
                with contextlib.suppress(queue.Empty):
                    self._queue.get_nowait()

    def close(self) -> None:
        self._closed.set()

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
                    self._unreachable(settings, t_request, str(err))
                else:
                    self._notify_error("The backend refused the request", str(err))
            except (ValidationError, SettingsError) as err:
                self._notify_error("Check the controls", error_text(err))
            except Exception as err:  # the dashboard must never die with a tab open
                self._notify_error("Unexpected error", f"{type(err).__name__}: {err}")
            with self.changed:
                self.changed.notify_all()

    def _unreachable(self, settings: Settings, t_request: float, message: str) -> None:
        self._notify_error(
            "Backend unreachable", f"{message}. Retrying every {RETRY_S:g} s; your last change is kept."
        )
        while not self._closed.is_set() and self._queue.empty():
            if self.api.health():
                self._clear_error()
                self._notify("Backend is back", "Re-running your last change.", auto_close_seconds=3)
                self.request_run(settings)
                return
            self._closed.wait(RETRY_S)

    def _notify(self, title: str, body: str, **kw: object) -> viser.NotificationHandle | None:
        self.notifications.append((title, body))
        add = getattr(self.client, "add_notification", None)  # a ViserServer in headless tests has none
        return add(title, body, **kw) if add is not None else None

    def _notify_error(self, title: str, body: str) -> None:
        self._clear_error()
        self._error_note = self._notify(title, body, color="red", with_close_button=True)
        self.status.content = f"⚠ **{title}**: {body}"

    def _clear_error(self) -> None:
        if self._error_note is not None:
            with contextlib.suppress(Exception):  # the user may have closed it already
                self._error_note.remove()
            self._error_note = None

    def _load_vessel(self, vessel_id: str) -> None:
        detail = self.api.vessel(vessel_id)
        # lengths only (the hull's L_pp, B, T and the rudders' l_x, l_y): a model's prime quantities of the
        # same name (Son & Nomoto's added-mass lever l_x) are not positions
        particulars = {p.name: p.value for p in detail.parameters if p.unit == "m"}
        self.detail = detail
        c = self.controls
        u = detail.nominal_speed_m_s
        with self._quietly(), self.client.atomic():
            c.vessel.value = vessel_id
            c.description.content = (
                f"_{detail.description}_  \nL = {detail.length_m:g} m, {detail.dof} DOF"
                + ("" if detail.dof >= 4 else " (no roll: the ship stays upright)")
            )
            c.speed.min, c.speed.max = round(0.3 * u, 1), round(1.6 * u, 1)
            c.speed.value = u
            c.max_angle.value = detail.steering.max_angle_deg
            c.max_rate.value = detail.steering.max_rate_deg_s
            c.time_constant.value = detail.steering.time_constant_s
        with self._quietly():
            self.params.load(detail.parameters)
            self.params.absolute.value = self.params.selected().value
            self.params.percent.value = 0.0
        self.scene.build(detail.hull_style, particulars)
        self.baseline = None
        c.clear_pin.disabled = True
        with self._quietly():
            self.manoeuvres.show_fields_for(self.manoeuvres.selected_kind(), detail.steering.max_angle_deg)

    def _run(self, settings: Settings, t_request: float) -> None:
        self.status.content = "_Simulating…_"
        if self.detail is None or settings.vessel != self.detail.id:
            self._load_vessel(settings.vessel)
            settings = Settings(
                vessel=settings.vessel,
                duration_s=settings.duration_s,
                kind=settings.kind,
                angle_deg=settings.angle_deg,
            )
            self.settings = settings
            self.params.show(settings)
        request = to_request(settings)
        result = self.api.simulate(request)
        linear_result = None
        if self.controls.linear.value:
            linear_result = self.api.simulate(to_request(settings, model="linear"))
        lin_key = (settings.vessel, settings.speed_m_s, settings.edits)
        linearization = self.linearization
        if lin_key != self._lin_key:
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
        with self._lock:
            self.settings = settings
            self.current = result
            self.current_run = current
            self.linear_run = (
                run_from(linear_result.time_s, linear_result.series.model_dump()) if linear_result else None
            )
            self.linearization = linearization
            self._lin_key = lin_key
            # a playing view starts the new run from the beginning; a paused one stays at its instant, so
            # a what-if change shows the new state there at once
            end = float(current.time_s[-1]) if current.time_s.size else 0.0
            self.playback.time_s = 0.0 if self.playback.playing else min(self.playback.time_s, end)
            self.runs_done += 1
        self._clear_error()
        note = (
            ""
            if result.status == "ok"
            else f" ⚠ **diverged** at {result.diverged_at_s:.1f} s: {result.message}"
        )
        latency = 1e3 * (time.perf_counter() - t_request)
        self.last_latency_ms = latency
        with self._quietly(), self.client.atomic():
            self.scrub.max = float(result.time_s[-1]) if result.time_s else 1.0
            self.scrub.value = round(self.playback.time_s, 1)
            self.plots.show(current, self.baseline, self.linear_run, self.playback.time_s)
            self.status.content = (
                f"Run {self.runs_done}: {self._describe(settings)} — {result.status}, "
                f"{len(result.time_s)} samples, backend {result.compute_ms:.1f} ms, "
                f"round trip {latency:.0f} ms{note}"
            )
        self._show_play_state()
        self.plots.show_track(current, self.baseline, self.linear_run, self.playback.time_s)
        if not self.playback.playing:
            self._draw_frame(markers=False)  # the paused ship at its instant of the new run
        if linearization is not None:
            self.linear.show(linearization)

    # --- manoeuvres ------------------------------------------------------------------------------------

    def _start_manoeuvre(self, report: bool) -> None:
        """Run a manoeuvre (or the report) off the callback thread; a click while one runs is ignored."""
        if not self._manoeuvre_busy.acquire(blocking=False):
            return
        threading.Thread(
            target=self._manoeuvre_job,
            args=(report,),
            name=f"rudderlab-manoeuvre-{self.client_id}",
            daemon=True,
        ).start()

    def _manoeuvre_job(self, report: bool) -> None:
        m = self.manoeuvres
        kind = m.selected_kind()
        try:
            m.busy(True, "the standard report" if report else manoeuvres_panel.KIND_LABELS[kind].lower())
            run = to_request(self._read())
            if report:
                rep = self.api.report(
                    ReportRequest(
                        vessel=run.vessel,
                        speed_m_s=run.initial_speed_m_s,
                        steering=run.steering,
                        parameters=run.parameters,
                        parameter_scale=run.parameter_scale,
                    )
                )
                self.report = rep
                m.show_report(rep)
            else:
                req = manoeuvres_panel.request_for(
                    run, kind, str(m.side.value), float(m.rudder.value), float(m.heading.value)
                )
                resp = self.api.manoeuvre(req)
                self.manoeuvre = resp
                if m.play.value and resp.time_s and resp.series is not None:  # 3D and plots first, then
                    self._play(run_from(resp.time_s, resp.series.model_dump()), resp.time_s[-1])  # the text
                    self.status.content = (
                        f"Manoeuvre: {manoeuvres_panel.KIND_LABELS[kind]} ({req.side}), "
                        f"{len(resp.time_s)} samples, backend {resp.compute_ms:.0f} ms — playing in 3D"
                    )
                m.show(resp)
            self._clear_error()
        except ApiError as err:
            m.text.content = f"⚠ {err}"
            self._notify_error("The manoeuvre failed", str(err))
        except (ValidationError, SettingsError) as err:
            m.text.content = f"⚠ {error_text(err)}"
            self._notify_error("Check the manoeuvre settings", error_text(err))
        except Exception as err:  # the dashboard must never die with a tab open
            self._notify_error("Unexpected error", f"{type(err).__name__}: {err}")
        finally:
            m.busy(False)
            self._manoeuvre_busy.release()
            with self.changed:
                self.changed.notify_all()

    # --- sensitivity ----------------------------------------------------------------------------------

    def _start_study(self) -> None:
        if not self._study_busy.acquire(blocking=False):
            return
        threading.Thread(
            target=self._study_job_run, name=f"rudderlab-study-{self.client_id}", daemon=True
        ).start()

    def _study_job_run(self) -> None:
        sp = self.sensitivity
        try:
            changes = sensitivity_panel.parse_changes(sp.changes.value)
            sp.busy(True)
            sp.text.content = "_Running the study…_"
            self.study_progress = []
            answer = self.api.sensitivity(sensitivity_panel.request_for(self._read(), changes))
            while isinstance(answer, SensitivityJob) and answer.status in ("queued", "running"):
                self._study_job = answer.job_id
                sp.progress.value = 100.0 * answer.progress
                self.study_progress.append(answer.progress)
                sp.text.content = f"_Running: {answer.runs_done} of {answer.runs} runs…_"
                self._closed.wait(0.2)
                answer = self.api.sensitivity_job(answer.job_id, rows_from=answer.rows_total)
            if isinstance(answer, SensitivityJob):  # finished: fetch every row once
                answer = self.api.sensitivity_job(answer.job_id)
                self.study_progress.append(answer.progress)
                if answer.status != "done":
                    sp.text.content = f"⚠ Study {answer.status}" + (
                        f": {answer.message}" if answer.message else ""
                    )
                    return
            self._study_bars = sensitivity_panel.bar_layout(answer, sp.selected_test(), len(sp.bars))
            self.study = answer  # before the bars appear, so a click at once finds them
            sp.show(answer, sp.selected_test())
        except sensitivity_panel.ChangesError as err:
            sp.text.content = f"⚠ {err}"
            self._notify_error("Check the changes", str(err))
        except ApiError as err:
            sp.text.content = f"⚠ {err}"
            self._notify_error("The study failed", str(err))
        except (ValidationError, SettingsError) as err:
            self._notify_error("Check the study settings", error_text(err))
        except Exception as err:  # the dashboard must never die with a tab open
            self._notify_error("Unexpected error", f"{type(err).__name__}: {err}")
        finally:
            self._study_job = None
            sp.busy(False)
            self._study_busy.release()
            with self.changed:
                self.changed.notify_all()

    def _load_bar(self, i: int, label: str) -> None:
        """A click on bar ``label`` of row ``i``: that parameter change, under the study's test, becomes
        the what-if run of the Run tab."""
        if i >= len(self._study_bars) or self.study is None:
            return
        name, changes = self._study_bars[i]
        options = list(self.sensitivity.bars[i].options)
        if label not in options:
            return
        change = changes[options.index(label)]
        settings = sensitivity_panel.what_if(self.settings, self.sensitivity.selected_test(), name, change)
        c, p = self.controls, self.params
        with self._quietly():
            c.kind.value = settings.kind
            c.angle.value = settings.angle_deg
            c.start.value = settings.start_s
            c.duration.value = settings.duration_s
            c.period_start.value = settings.period_start_s
            c.period_end.value = settings.period_end_s
            c.show_fields_for(settings.kind)
            label_of = {v: k for k, v in p.by_label.items()}
            if name in label_of:
                p.choice.value = label_of[name]
                p.percent.value = change
        self.settings = settings
        p.show(settings)
        self._notify(
            "What-if loaded", f"{name} {change:+g} % under the {settings.kind} test", auto_close_seconds=4
        )
        self.request_run(settings)

    def _play(self, run: Run, end_s: float) -> None:
        """Show ``run`` as the current time history (3D view, plots) from its start."""
        with self._lock:
            self.current_run = run
            self.linear_run = None  # the linear overlay belongs to the Run tab's command
            self.playback.time_s = 0.0
            self.playback.playing = True
        with self._quietly(), self.client.atomic():
            self.scrub.max = float(end_s) if end_s > 0 else 1.0
            self.scrub.value = 0.0
            self.plots.show(run, self.baseline, None, 0.0)
        self._show_play_state()
        self.plots.show_track(run, self.baseline, None, 0.0)

    def _refresh_plots(self) -> None:
        with self._lock:
            current, baseline, linear = self.current_run, self.baseline, self.linear_run
        if current is None:
            return
        self.plots.show(current, baseline, linear, self.playback.time_s)
        self.plots.show_track(current, baseline, linear, self.playback.time_s)

    # --- animation ------------------------------------------------------------------------------------

    def _animate(self) -> None:
        last = time.perf_counter()
        last_marker = last_text = 0.0
        while not self._closed.is_set():
            now = time.perf_counter()
            dt, last = now - last, now
            run = self.current_run
            pb = self.playback
            if run is not None and run.time_s.size and pb.playing:
                pb.time_s = min(pb.time_s + dt * pb.speed, float(run.time_s[-1]))
                if pb.time_s >= run.time_s[-1]:
                    pb.playing = False
                    self._show_play_state()
                markers = now - last_marker >= MARKER_EVERY_S
                text = now - last_text >= READOUT_EVERY_S or not pb.playing
                if markers:
                    last_marker = now
                if text:
                    last_text = now
                self._draw_frame(markers=markers, text=text)
            self._closed.wait(max(0.0, FRAME_S - (time.perf_counter() - now)))

    def _draw_frame(self, markers: bool, text: bool = True) -> None:
        """The ship, rudders, track and camera at the playback time; the readout and scrubber if ``text``,
        the plots' markers if ``markers``."""
        with self._lock:
            run = self.current_run
            baseline, linear = self.baseline, self.linear_run
        if run is None or not run.time_s.size:
            return
        t = self.playback.time_s
        s = run.series
        i = int(np.clip(np.searchsorted(run.time_s, t), 0, run.time_s.size - 1))

        def at(name: str) -> float:
            """The series at the playback time; 0 for a channel the model lacks, which only the pose uses
            (no roll DOF: the ship stays upright). The readout says so instead of showing the 0."""
            return float(np.interp(t, run.time_s, s[name])) if name in s else 0.0

        def shown(name: str, fmt: str, unit: str, missing: str) -> str:
            return f"{at(name):{fmt}}{unit}" if name in s else missing

        north, east = at("north_m"), at("east_m")
        psi, phi = math.radians(at("heading_deg")), math.radians(at("heel_deg"))
        self.frames += 1
        with self._quietly(), self.client.atomic():
            self.scene.update(north, east, psi, phi, math.radians(at("rudder_deg")))
            k = stride(i + 1, 600)
            if "north_m" in s:
                self.scene.set_track(
                    np.append(s["north_m"][: i + 1 : k], north), np.append(s["east_m"][: i + 1 : k], east)
                )
            if self.playback.follow:
                self.scene.follow(north, east, psi)
        if not text:
            if markers:
                self.plots.show(run, baseline, linear, t)
            return
        with self._quietly(), self.client.atomic():
            self.scrub.value = round(t, 1)
            no_roll = "no roll DOF in this model"
            self.readout.content = (
                f"t = **{t:.1f} s** | heel **{shown('heel_deg', '+.2f', '°', no_roll)}** | "
                f"heading **{at('heading_deg'):+.1f}°** | "
                f"p {shown('roll_rate_deg_s', '+.2f', '°/s', '—')} | r {at('yaw_rate_deg_s'):+.3f}°/s | "
                f"U {shown('speed_m_s', '.2f', ' m/s', 'no surge/sway DOF')} | "
                f"δ {at('rudder_deg'):+.1f}° (cmd {at('rudder_command_deg'):+.1f}°)"
                + (f" | n {at('shaft_speed_rpm'):.1f} rpm" if "shaft_speed_rpm" in s else "")
            )
        if markers:
            self.plots.show(run, baseline, linear, t)
