"""One module per GUI panel; each builds its handles and wires them: user input goes to the worker (or the
state), the worker's announcements come back as drawing. Figures and texts come from ``frontend.figures``."""

from __future__ import annotations

from dataclasses import dataclass

import viser

from frontend.notices import Notices
from frontend.state import Events, SessionState
from frontend.worker import Worker


@dataclass
class Context:
    """What a panel is built with: the tab's client (for ``atomic()``), its GUI, state, announcements,
    worker and notices."""

    client: viser.ClientHandle | viser.ViserServer
    gui: viser.GuiApi
    state: SessionState
    events: Events
    worker: Worker
    notices: Notices
