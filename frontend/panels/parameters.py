"""Parameter editor: pick any coefficient or particular, see its symbol, unit and published value, change it
by percent (slider) or to an absolute value, reset one or all."""

from __future__ import annotations

from dataclasses import dataclass

import viser

from frontend.state import ParameterEdit, Settings
from shared_models import ParameterInfo


def label(p: ParameterInfo) -> str:
    return f"{p.name}  ({p.group})"


def describe(p: ParameterInfo, edit: ParameterEdit | None) -> str:
    now = p.value
    if edit is not None:
        now = edit.absolute if edit.absolute is not None else p.value * (1 + edit.percent / 100)
    derived = " Derived: recomputed from its inputs unless changed here." if p.derived else ""
    return (
        f"**{p.symbol}** = {p.value:.6g} {p.unit} (published, {p.source})  \n"
        f"now: **{now:.6g} {p.unit}** (admissible: {p.admissible})  \n{p.description}{derived}"
    )


def summary(edits: tuple[tuple[str, ParameterEdit], ...], params: dict[str, ParameterInfo]) -> str:
    if not edits:
        return "_All parameters at their published values._"
    rows = []
    for name, e in edits:
        unit = params[name].unit if name in params else ""
        rows.append(
            f"- `{name}`: "
            + (f"= {e.absolute:.6g} {unit}" if e.absolute is not None else f"{e.percent:+.0f} %")
        )
    return "**Changed:**\n" + "\n".join(rows)


@dataclass
class ParameterPanel:
    choice: viser.GuiDropdownHandle[str]
    info: viser.GuiMarkdownHandle
    percent: viser.GuiSliderHandle[float]
    absolute: viser.GuiNumberHandle[float]
    apply_absolute: viser.GuiButtonHandle
    reset_one: viser.GuiButtonHandle
    reset_all: viser.GuiButtonHandle
    changed: viser.GuiMarkdownHandle
    params: dict[str, ParameterInfo]
    by_label: dict[str, str]

    def load(self, parameters: list[ParameterInfo]) -> None:
        """The parameters the vessel's model uses (changing an unused one would change nothing, and the
        service refuses it)."""
        used = [p for p in parameters if p.unused is None]
        self.params = {p.name: p for p in used}
        self.by_label = {label(p): p.name for p in used}
        self.choice.options = list(self.by_label)
        self.choice.value = next(iter(self.by_label))

    def selected(self) -> ParameterInfo:
        return self.params[self.by_label[self.choice.value]]

    def show(self, settings: Settings) -> None:
        p = self.selected()
        edit = dict(settings.edits).get(p.name)
        self.info.content = describe(p, edit)
        self.changed.content = summary(settings.edits, self.params)


def build(gui: viser.GuiApi) -> ParameterPanel:
    with gui.add_folder("Parameters", expand_by_default=False):
        choice = gui.add_dropdown("Parameter", options=["(loading)"])
        info = gui.add_markdown("")
        percent = gui.add_slider("Change (%)", min=-50.0, max=50.0, step=1.0, initial_value=0.0)
        absolute = gui.add_number("Absolute value", initial_value=0.0, step=1e-6)
        apply_absolute = gui.add_button("Set absolute value")
        reset_one = gui.add_button("Reset this parameter")
        reset_all = gui.add_button("Reset all parameters")
        changed = gui.add_markdown("")
    return ParameterPanel(
        choice, info, percent, absolute, apply_absolute, reset_one, reset_all, changed, {}, {}
    )
