"""A backend job's controls, the same in every tab that runs one (Sensitivity, Uncertainty, Identify): the
button that starts it, Cancel, and right under them a progress bar, orange and striped (the theme's thin
blue bar was hard to see), with the tab's status text in bold saying how far it is.

:func:`add_job_controls` builds the three; a panel that has them and its status text (``text``) takes
:class:`JobControls` as a base for showing a job started, running and over. What is polled, and how a
job's end is said, is the worker's (:mod:`frontend.jobs`)."""

from __future__ import annotations

from typing import ClassVar

import viser


def add_job_controls(
    gui: viser.GuiApi, label: str, icon: viser.IconName
) -> tuple[viser.GuiButtonHandle, viser.GuiButtonHandle, viser.GuiProgressBarHandle]:
    """The button ``label`` that starts the job, Cancel (off until a job runs), and the progress bar
    (hidden until then)."""
    run = gui.add_button(label, icon=icon)
    cancel = gui.add_button("Cancel", icon=viser.Icon.PLAYER_STOP, disabled=True)
    progress = gui.add_progress_bar(0.0, animated=True, visible=False, color="orange")
    return run, cancel, progress


class JobControls:
    """What a job shows in a panel with the handles of :func:`add_job_controls` and a status ``text``;
    ``running``: the status from the start until the first progress ("Running the study")."""

    run: viser.GuiButtonHandle
    cancel: viser.GuiButtonHandle
    progress: viser.GuiProgressBarHandle
    text: viser.GuiMarkdownHandle
    running: ClassVar[str]

    def busy(self, on: bool) -> None:
        """A job started (``on``: the button off, Cancel on, the bar at 0) or over (the bar hidden)."""
        self.run.disabled = on
        self.cancel.disabled = not on
        self.progress.visible = on
        if on:
            self.progress.value = 0.0
            self.text.content = f"**{self.running}…**"

    def show_fraction(self, fraction: float, said: str) -> None:
        """The bar at ``fraction`` (0 to 1) of the job, and ``said`` (how far, in words) as the status."""
        self.progress.value = 100.0 * fraction
        self.text.content = f"**{said}…**"
