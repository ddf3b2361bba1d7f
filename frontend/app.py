"""The viser server: a :class:`~frontend.session.Session` per browser tab, talking to the backend by REST."""

from __future__ import annotations

import threading

import viser

from frontend.client import ApiError, RudderLabClient
from frontend.session import Session
from shared_models import VesselSummary


class Dashboard:
    def __init__(self, api_url: str, host: str = "127.0.0.1", port: int = 8080) -> None:
        self.api = RudderLabClient(api_url)
        self.server = viser.ViserServer(host=host, port=port, label="RudderLab")
        self.server.gui.configure_theme(show_share_button=False)
        self.sessions: dict[int, Session] = {}
        self._lock = threading.Lock()
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)

    @property
    def port(self) -> int:
        return self.server.get_port()

    def _vessels(self) -> list[VesselSummary]:
        try:
            return self.api.vessels()
        except ApiError:
            # the backend may not be up yet: offer the seed ships; the session reports and retries
            return [
                VesselSummary(
                    id=i, name=i, description="", length_m=1.0, nominal_speed_m_s=1.0, dof=4, source=""
                )
                for i in ("naval_vessel", "container_rpmm")
            ]

    def _connect(self, client: viser.ClientHandle) -> None:
        session = Session(client, self.api, self._vessels())
        with self._lock:
            self.sessions[client.client_id] = session

    def _disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            session = self.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()

    def stop(self) -> None:
        with self._lock:
            for s in self.sessions.values():
                s.close()
        self.server.stop()
        self.api.close()
