"""A browser tab without a browser: viser's own ``CameraHandle`` on a server's GUI and scene.

A ``ViserServer`` has no camera (only a connected client has one), so a session built on it never moves a
camera and a camera bug goes unseen. :class:`HeadlessClient` gives the session the server's ``gui``,
``scene`` and ``atomic()`` plus a real :class:`viser.CameraHandle` whose messages go nowhere: its
``position`` and ``look_at`` setters are viser's (the position setter moves ``look_at`` by the same offset),
as a browser's camera starts (an initial view a browser would report at connect).
"""

from __future__ import annotations

import time
from contextlib import AbstractContextManager
from typing import Any

import numpy as np
import viser


class _Discard:
    def queue_message(self, message: object) -> None:
        pass


class HeadlessClient:
    client_id = 0

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self.gui = server.gui
        self.scene = server.scene
        self._websock_connection = _Discard()  # what CameraHandle sends its messages through
        self.camera = viser.CameraHandle(self)  # type: ignore[arg-type]
        state = self.camera._state
        state.position = np.array([-200.0, 0.0, 100.0])
        state.look_at = np.zeros(3)
        state.up_direction = np.array([0.0, 0.0, 1.0])
        state.wxyz = np.array([1.0, 0.0, 0.0, 0.0])
        state.update_timestamp = time.time()

    def atomic(self) -> AbstractContextManager[None]:
        return self.server.atomic()

    def __getattr__(self, name: str) -> Any:
        raise AttributeError(name)  # no add_notification etc.: the session records its notices itself
