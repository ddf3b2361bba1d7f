"""The dashboard's state for one browser tab, and the requests it implies. No viser imports.

- :mod:`~frontend.state.commands`: the rudder command kinds as the dashboard edits them (one entry each);
- :mod:`~frontend.state.settings`: what the user set (:class:`Settings`, one command value);
- :mod:`~frontend.state.requests`: the requests those settings imply (:func:`to_request`...);
- :mod:`~frontend.state.runs`: runs as drawn, the compared runs, the playback position;
- :mod:`~frontend.state.session_state`: what a tab shows (:class:`SessionState`, written by the worker);
- :mod:`~frontend.state.events`: the typed announcements and their bus (:class:`Events`).
- :mod:`~frontend.state.ship_table`: an own ship's coefficient table from lines or a file, and its
  ``POST /vessels`` body (the Ship tab's, :mod:`frontend.panels.ship`).
"""

from frontend.state.commands import BY_KIND, KINDS, BadCommand, Command, SettingsError, parse_series
from frontend.state.events import Events
from frontend.state.requests import (
    COURSE_CHANGE_DEG,
    SENSITIVITY_TESTS,
    ChangesError,
    UncertaintySettings,
    manoeuvre_request,
    overrides,
    parse_changes,
    report_request,
    sensitivity_request,
    to_request,
    uncertainty_request,
    what_if,
    what_if_changes,
)
from frontend.state.runs import (
    MAX_COMPARED,
    Compared,
    Playback,
    Run,
    order_line,
    run_from,
    unique_label,
    wrap_deg,
)
from frontend.state.session_state import SessionState
from frontend.state.settings import (
    ParameterEdit,
    Settings,
    describe,
    environment,
    environment_settings,
    sea_state,
    settings_from_request,
)

__all__ = [
    "BY_KIND",
    "COURSE_CHANGE_DEG",
    "KINDS",
    "MAX_COMPARED",
    "SENSITIVITY_TESTS",
    "BadCommand",
    "ChangesError",
    "Command",
    "Compared",
    "Events",
    "ParameterEdit",
    "Playback",
    "Run",
    "SessionState",
    "Settings",
    "SettingsError",
    "UncertaintySettings",
    "describe",
    "environment",
    "environment_settings",
    "manoeuvre_request",
    "order_line",
    "overrides",
    "parse_changes",
    "parse_series",
    "report_request",
    "run_from",
    "sea_state",
    "sensitivity_request",
    "settings_from_request",
    "to_request",
    "uncertainty_request",
    "unique_label",
    "what_if",
    "what_if_changes",
    "wrap_deg",
]
