"""Issue 26's Ship tab in real headless Chromium: a ship typed in from its main particulars (a beam wider
than the ship refused beside its box first), saved (its id, delete token and link shown), picked in the
Run tab's vessel picker among the marked stored ships and run (the plots drawn), then its ``?vessel=`` link
opened in a new page: the ship chosen in the picker, its run and its Model tab. A table file loaded through
the upload button. Screenshots in artifacts/screenshots/26_*.png. Every wait is for a condition; the
timeouts are a safety net for a busy machine."""

from __future__ import annotations

import uuid
from html import escape
from pathlib import Path

import httpx
import pytest
from playwright.sync_api import Locator, Page, expect

from frontend.app import Dashboard
from frontend.panels.ship import FROM_TABLE
from frontend.session import Session
from shared_models.particulars import PARTICULARS as PARTICULARS_SPEC
from tests.frontend.e2e.test_browser import (
    MATH_RENDERED,
    TIMEOUT_MS,
    UPLOTS_PAINTED,
    choose,
    open_tab,
    shot,
    wait_text,
    wait_until,
)

pytestmark = [pytest.mark.browser, pytest.mark.timeout(900)]

# a 120 m general cargo ship, not the tab's example (so its definition, and its id, are new)
PARTICULARS = {
    "Length (m)": "120",
    "Beam (m)": "19.5",
    "Draught (m)": "7.2",
    "Block coefficient": "0.62",
    "LCG (m)": "-0.8",
    "Yaw radius of gyration (m)": "30",
    "Service speed (m/s)": "7.5",
    "Rudder area (m²)": "17",
    "Rudder height (m)": "5.8",
    "Propeller diameter (m)": "4.6",
}


def box(page: Page, label: str) -> Locator:
    """The visible text box labelled ``label`` (its whole text: viser breaks a label after "_" with a
    ``<wbr>``, so "L_pp" is two text nodes)."""
    return (
        page.locator(
            f"xpath=//label[normalize-space(.)='{label}']/ancestor::div[contains(@class,"
            "'mantine-Flex-root')][1]//input[not(@role='combobox') and not(@type='hidden')]"
        )
        .locator("visible=true")
        .first
    )


def type_in(page: Page, label: str, text: str) -> None:
    b = box(page, label)
    b.click()
    b.fill(text)
    b.press("Enter")


def test_a_ship_typed_in_is_saved_picked_run_and_opened_by_its_link(
    browser: object, dashboard: Dashboard, api_url: str, tmp_path: Path
) -> None:
    page, session = open_tab(browser, dashboard)
    page.get_by_role("tab", name="Ship", exact=True).click()
    wait_text(page, "Define your own ship")
    name = f"Cargo {uuid.uuid4().hex[:6]}"
    type_in(page, "Name", name)
    wait_until("the name read", lambda: session.ship.name.value == name, 60.0)
    # every required particular's box says its unit (the label), and under it its symbol, allowed range
    # and meaning (the optional ones are in a folder shut at first)
    for p in (p for p in PARTICULARS_SPEC if p.required):
        unit = f" {p.unit}" if p.unit else ""
        wait_text(page, f"{p.symbol} {p.allowed()}{unit}: {p.meaning}")
        assert box(page, f"{p.label} ({p.unit})" if p.unit else p.label).count() == 1, p.name
    box(page, "Draught (m)").scroll_into_view_if_needed()
    shot(page, "26_ship_particulars")
    # a beam wider than the length: refused beside its box, which keeps the text
    type_in(page, "Beam (m)", "150")
    wait_text(page, "must be in (0, L_pp) m (L_pp = 140 m), got 150 m")
    box(page, "Beam (m)").scroll_into_view_if_needed()
    shot(page, "26_ship_refused_beam")
    for label, text in PARTICULARS.items():
        type_in(page, label, text)
    # each value read and checked (the box's text, then its callback's range check: 19.5 m is inside
    # (0, 120) m, so the beam's refusal is gone from the session and the page)
    wait_until(
        "every particular read and accepted",
        lambda: all(
            f.box.value == float(PARTICULARS[lbl]) and not f.box.error and not f.why
            for f in session.ship.form.fields.values()
            if (lbl := f.box.label) in PARTICULARS
        ),
        60.0,
    )
    page.wait_for_function("() => !document.body.innerText.includes('got 150 m')")
    assert session.ship.form.values_now()["beam_m"] == 19.5
    page.get_by_role("button", name="Save the ship").click()
    wait_text(page, "Keep it")
    saved = session.ship.saved
    assert saved is not None and saved.name == name and saved.delete_token
    wait_text(page, saved.delete_token)
    wait_text(page, f"/?vessel={saved.id}")
    wait_text(page, "Warnings")
    page.get_by_text("Keep it").scroll_into_view_if_needed()
    shot(page, "26_ship_saved")
    page.locator("tr[data-parameter='Y_v']").first.scroll_into_view_if_needed()
    shot(page, "26_ship_table")
    try:
        # the Run tab's picker lists it, marked; picked there, it runs and the plots are drawn
        page.get_by_role("tab", name="Run", exact=True).click()
        label = f"★ {name} (stored)"
        page.locator(
            "xpath=//label[normalize-space(text())='Vessel']/ancestor::div[contains(@class,"
            "'mantine-Flex-root')][1]//input[@role='combobox']"
        ).first.click()
        option = page.get_by_role("option", name=label, exact=True)
        option.wait_for()
        shot(page, "26_ship_picker")
        option.click()
        wait_until(
            "the stored ship's run shown",
            lambda: (
                session.state.current is not None
                and session.state.current.vessel == saved.id
                and session.state.runs_shown == session.state.runs_done
            ),
        )
        wait_text(page, f"{saved.id}, step")
        page.wait_for_function(UPLOTS_PAINTED)
        shot(page, "26_ship_run")
        # its link in a new page: the ship chosen, its run drawn, its Model tab
        before = set(dashboard.sessions)
        other = browser.new_page(viewport={"width": 1500, "height": 950})  # type: ignore[attr-defined]
        other.set_default_timeout(TIMEOUT_MS)
        other.goto(f"http://127.0.0.1:{dashboard.port}/?vessel={saved.id}")
        assert other.url.endswith(f"/vessel/{saved.id}/")
        wait_text(other, f"Run 1: {saved.id}")
        linked = next(dashboard.sessions[k] for k in set(dashboard.sessions) - before)
        assert isinstance(linked, Session) and linked.state.settings.vessel == saved.id
        picker = other.locator(
            "xpath=//label[normalize-space(text())='Vessel']/ancestor::div[contains(@class,"
            "'mantine-Flex-root')][1]//input[@role='combobox']"
        ).first
        expect(picker).to_have_value(label, timeout=TIMEOUT_MS)
        other.wait_for_function(UPLOTS_PAINTED)
        shot(other, "26_vessel_link")
        other.get_by_role("tab", name="Model", exact=True).click()
        wait_text(other, f"stored ship {saved.id}")
        other.wait_for_function(MATH_RENDERED, arg=".rl-equations")
        # documented as a built-in: its family's equations with their paper, and every parameter's row
        # with the source the backend gave it (the regression, or the particular it was given as)
        model = linked.model
        assert "Yasukawa &amp; Yoshimura (2015)" in model.equations.content
        wait_text(other, "Yasukawa & Yoshimura (2015) eqs.")
        # on the page: the linear sway derivative from Kijima et al. (1990), as the backend's table says
        # (the row in the page: the session has set the table it shows)
        y_v = next(p for p in saved.parameters if p.name == "Y_v")
        assert y_v.source.startswith("Kijima")
        row = other.locator(".rl-parameters tr[data-parameter='Y_v']").first
        row.wait_for()
        assert "Kijima" in row.inner_text()
        row.scroll_into_view_if_needed()
        shot(other, "26_vessel_link_model_table")
        table_html = model.table.content.replace("&#x27;", "'")
        for p in saved.parameters:
            assert f'data-parameter="{p.name}"' in table_html, p.name
            assert escape(p.source).replace("&#x27;", "'") in table_html, (p.name, p.source)
        shot(other, "26_vessel_link_model")
        other.close()
        # a table file through the upload button: the starting ship's values changed, highlighted
        page.get_by_role("tab", name="Ship", exact=True).click()
        choose(page, "Define from", FROM_TABLE)
        choose(page, "Start from", "naval_vessel")
        wait_until("the starting ship's table", lambda: "T_delta" in session.ship.base_table.content, 60.0)
        table = tmp_path / "stiffer.csv"
        table.write_text("name,value\nT_delta,2.5\n")
        page.locator("input[type='file']").first.set_input_files(str(table))
        wait_until("the table loaded", lambda: "T_delta, 2.5" in str(session.ship.values.value), 60.0)
        wait_text(page, "Table loaded")
        shot(page, "26_table_loaded")
    finally:
        httpx.delete(
            f"{api_url}/api/v1/vessels/{saved.id}",
            headers={"Authorization": f"Bearer {saved.delete_token}"},
            timeout=60,
        )
        page.close()
