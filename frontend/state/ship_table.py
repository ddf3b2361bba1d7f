"""A user's own ship as the Ship tab sends it (``POST /vessels``), without the GUI: its name, and a
coefficient table read from typed lines or a file, then the request's body. No viser imports.

- :func:`parse_lines`: "name, value" lines (typed in the tab, or a CSV's rows) into ``{name: value}``;
- :func:`parse_table`: a file (JSON: a ``{"parameters": ...}`` body, a ``GET /vessels/{id}`` answer, or
  ``{name: value}``; CSV: ``name,value``) into a :class:`Table`, with what else it says about the ship;
- :func:`ship_name` and :func:`table_body`: the name checked, and the body of a table ship.

A refusal names what is wrong (the line, the key): ValueError from the parsers, :class:`SettingsError`
naming the request field from the body's builders. The tab itself (its controls, saving, the derived
table, stored ships) is :mod:`frontend.panels.ship`; the main-particulars form,
:mod:`frontend.panels.ship_form`."""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from typing import Any

from frontend.state.commands import SettingsError
from shared_models.stored_vessels import MAX_VESSEL_NAME

MAX_TABLE_BYTES = 512_000  # a file larger than any definition the backend stores (256 kB of JSON)


@dataclass
class Table:
    """A coefficient table as a file gives it: the values, and what else the file says about the ship."""

    parameters: dict[str, float]
    family: str | None = None
    base: str | None = None
    name: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)  # options, description, source, hull_style


def _number(raw: object, where: str) -> float:
    if isinstance(raw, bool) or not isinstance(raw, int | float | str):
        raise ValueError(f"{where}: {raw!r:.40} is not a number")
    try:
        x = float(raw)
    except ValueError:
        raise ValueError(f"{where}: “{raw}” is not a number") from None
    if not math.isfinite(x):
        raise ValueError(f"{where}: {raw} is not a finite number")
    return x


def parse_lines(text: str) -> dict[str, float]:
    """ "name, value" lines (also "name = value", "name value", "name;value"); blank lines and lines from
    "#" on ignored, a header "name,value" skipped. A bad line raises ValueError naming its number."""
    out: dict[str, float] = {}
    for i, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        for sep in (",", "=", ";", "\t", " "):
            if sep in line:
                name, _, value = line.rpartition(sep)
                break
        else:
            raise ValueError(f"line {i}: “{line[:40]}” is not “name, value”")
        name = name.strip().strip('"').strip()
        value = value.strip().strip('"')
        if i == 1 and name.lower() == "name" and value.lower() == "value":
            continue
        if not name:
            raise ValueError(f"line {i}: no parameter name before the value")
        if name in out:
            raise ValueError(f"line {i}: {name} given twice")
        out[name] = _number(value, f"line {i} ({name})")
    return out


def parse_table(filename: str, content: bytes) -> Table:
    """A table file: JSON (a POST /vessels table body, a GET /vessels/{id} answer whose ``parameters`` is a
    list of {name, value}, or a plain {name: value} object) or CSV ("name,value" rows). ValueError: why
    not, with the line or key."""
    if len(content) > MAX_TABLE_BYTES:
        raise ValueError(f"the file is {len(content)} bytes; at most {MAX_TABLE_BYTES}")
    try:
        text = content.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ValueError("the file is not UTF-8 text (JSON or CSV)") from None
    if filename.lower().endswith(".json") or text.lstrip().startswith(("{", "[")):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise ValueError(f"not valid JSON: {err.msg} at line {err.lineno}") from None
        return _json_table(data)
    rows = list(csv.reader(io.StringIO(text)))
    lines = "\n".join(",".join(cell.strip() for cell in row[:2]) if row else "" for row in rows)
    for i, row in enumerate(rows, start=1):
        if len(row) > 2 and any(cell.strip() for cell in row[2:]):
            raise ValueError(f"line {i}: {len(row)} columns; a table is “name,value”")
    return Table(parse_lines(lines))


def _json_table(data: object) -> Table:
    if not isinstance(data, dict):
        raise ValueError('the JSON is not an object ({"parameters": …} or {name: value})')
    if "parameters" not in data:  # {name: value}
        return Table({str(k): _number(v, str(k)) for k, v in data.items()})
    params = data["parameters"]
    if isinstance(params, list):  # GET /vessels/{id}: [{"name", "value", ...}]
        values = {}
        for i, row in enumerate(params):
            if not isinstance(row, dict) or "name" not in row or "value" not in row:
                raise ValueError(f"parameters[{i}] has no name and value")
            values[str(row["name"])] = _number(row["value"], str(row["name"]))
    elif isinstance(params, dict):
        values = {str(k): _number(v, f"parameters.{k}") for k, v in params.items()}
    else:
        raise ValueError("parameters is neither an object nor a list of {name, value}")
    extra = {k: data[k] for k in ("options", "description", "source", "hull_style") if data.get(k)}
    family = data.get("family") if isinstance(data.get("family"), str) else None
    base = data.get("base") if isinstance(data.get("base"), str) else None
    name = data.get("name") if isinstance(data.get("name"), str) else None
    if isinstance(data.get("definition"), dict):  # a GET answer of a stored ship: its family's options
        extra.setdefault("options", data["definition"].get("options") or {})
    return Table(values, family=None if base else family, base=base, name=name, extra=extra)


# --- the request ---------------------------------------------------------------------------------------


def ship_name(raw: str) -> str:
    """The name as sent (trimmed); SettingsError on ``name`` if it is empty or too long."""
    name = raw.strip()
    if not 1 <= len(name) <= MAX_VESSEL_NAME:
        raise SettingsError(f"give the ship a name of 1 to {MAX_VESSEL_NAME} characters", "name")
    return name


def table_body(name: str, lines: str, base: str, family: str, extra: dict[str, Any]) -> dict[str, object]:
    """The POST /vessels body of a table ship: the ``lines`` on the ship ``base`` (its id), or, when
    ``base`` is "", the whole table of ``family`` with what the file said about it (``extra``: options,
    description...). SettingsError on ``parameters`` naming the bad line."""
    try:
        params = parse_lines(lines)
    except ValueError as err:
        raise SettingsError(str(err), "parameters") from None
    body: dict[str, object] = {"from": "table", "name": name, "parameters": params}
    if base:
        body["base"] = base
    else:
        body["family"] = family
        body.update(extra)
    return body
