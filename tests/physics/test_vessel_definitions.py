"""Vessels as data: every built-in ship dumped to JSON and loaded again is the same ship, bit for bit; a
definition with a bad field is refused naming it; the formula evaluator admits arithmetic and nothing else."""

from __future__ import annotations

import copy
import json
import math
import random
from typing import Any

import numpy as np
import pytest

from backend.api.convert.vessels import vessel_detail
from backend.ships import commands, docs, integrate, linearize, simulate
from backend.ships.errors import DefinitionError, ShipsError
from backend.ships.families import REGISTRY, family_of, get_family, rpmm4
from backend.ships.formula import Formula
from backend.ships.loads import WINDAGE
from backend.ships.vessels import BUILTIN, DATA, VESSELS, Vessel, VesselDefinition
from tests.physics.helpers import DEG


def roundtrip(vessel_id: str) -> Vessel:
    """The built-in ship through its JSON text and back."""
    text = json.dumps(VESSELS[vessel_id].definition.to_json())  # type: ignore[union-attr]
    return Vessel.from_definition(VesselDefinition.from_json(json.loads(text)))


def same_arrays(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> bool:
    return a.keys() == b.keys() and all(
        a[k].dtype == b[k].dtype and a[k].shape == b[k].shape and a[k].tobytes() == b[k].tobytes() for k in a
    )


@pytest.mark.parametrize("vessel_id", BUILTIN)
def test_a_built_in_ship_dumped_and_loaded_runs_bit_identically(vessel_id: str) -> None:
    original, loaded = VESSELS[vessel_id], roundtrip(vessel_id)
    assert loaded.rhs is original.rhs and family_of(loaded.rhs) == family_of(original.rhs)
    for command, duration in ((commands.Step(10 * DEG), 60.0), (commands.ZigZag(10 * DEG, 10 * DEG), 150.0)):
        a = simulate.simulate(original, command, duration=duration)
        b = simulate.simulate(loaded, command, duration=duration)
        assert a.status == b.status == "ok"
        assert same_arrays(a.series, b.series)
        assert np.array_equal(a.time, b.time)
    speed = original.nominal_speed
    for method in linearize.available_methods(original):
        la = linearize.linearize(original, dict(original.table.published), speed, method)
        lb = linearize.linearize(loaded, dict(loaded.table.published), speed, method)
        assert la.A.tobytes() == lb.A.tobytes() and la.B.tobytes() == lb.B.tobytes()
    assert linearize.available_methods(loaded) == linearize.available_methods(original)


@pytest.mark.parametrize("vessel_id", BUILTIN)
def test_a_loaded_ship_has_the_same_table_and_the_same_get_vessels_answer(vessel_id: str) -> None:
    original, loaded = VESSELS[vessel_id], roundtrip(vessel_id)
    assert list(loaded.table) == list(original.table)
    published_a = np.array([original.table.published[n] for n in original.table.names])
    published_b = np.array([loaded.table.published[n] for n in loaded.table.names])
    assert published_a.tobytes() == published_b.tobytes()
    assert vessel_detail(loaded).model_dump() == vessel_detail(original).model_dump()
    assert loaded.definition is not None and original.definition is not None
    assert loaded.definition == original.definition
    assert loaded.definition.to_json() == original.definition.to_json()
    # the data file is the definition, without the windage estimate kept in windage.json
    on_disk = json.loads((DATA / f"{vessel_id}.json").read_text(encoding="utf-8"))
    assert {**on_disk, "windage": WINDAGE[vessel_id]} == original.definition.to_json()


@pytest.mark.parametrize("vessel_id", BUILTIN)
def test_the_loads_of_a_loaded_ship_are_the_same(vessel_id: str) -> None:
    original, loaded = VESSELS[vessel_id], roundtrip(vessel_id)
    assert original.loads is not None and loaded.loads is not None
    values = dict(original.table.published)
    a, b = original.loads(values, original.nominal_speed), loaded.loads(values, original.nominal_speed)
    assert a.gain.tobytes() == b.gain.tobytes() and a.windage == b.windage and a.targets == b.targets


def test_a_definition_without_windage_takes_no_loads() -> None:
    data = VESSELS["mariner"].definition.to_json()  # type: ignore[union-attr]
    del data["windage"]
    assert Vessel.from_definition(VesselDefinition.from_json(data)).loads is None


def test_every_built_in_family_is_used_and_a_new_ship_of_one_compiles_nothing() -> None:
    # sway_yaw and mmg4 have no built-in ship: their ships come from particulars (test_particulars.py and
    # test_mmg4.py run them)
    assert {v.family for v in VESSELS.values()} == set(REGISTRY) - {"sway_yaw", "mmg4"}
    data = VESSELS["naval_vessel"].definition.to_json()  # type: ignore[union-attr]
    data["id"], data["name"] = "my_patrol_boat", "A patrol boat"
    by_name = {p["name"]: p for p in data["parameters"]}
    by_name["N_|u|r"]["value"] *= 1.5
    boat = Vessel.from_definition(VesselDefinition.from_json(data))
    # the same kernels as the built-in ship, called with the same family number: the kernels take numbers
    mine, builtin = integrate.kernels(boat.rhs), integrate.kernels(VESSELS["naval_vessel"].rhs)
    assert mine.run.func is builtin.run.func and mine.run.args == builtin.run.args
    b = simulate.simulate("naval_vessel", commands.Step(10 * DEG), duration=60.0)
    compiled = (integrate.run.signatures, integrate.run_batch.signatures)
    a = simulate.simulate(boat, commands.Step(10 * DEG), duration=60.0)
    assert (integrate.run.signatures, integrate.run_batch.signatures) == compiled  # nothing compiled
    assert a.status == "ok" and abs(a.series["psi"][-1]) < abs(b.series["psi"][-1])  # more yaw damping


def definition_json(vessel_id: str = "kvlcc2_l7") -> dict[str, Any]:
    return copy.deepcopy(VESSELS[vessel_id].definition.to_json())  # type: ignore[union-attr]


def with_parameter(data: dict[str, Any], name: str, **changes: Any) -> dict[str, Any]:
    for p in data["parameters"]:
        if p["name"] == name:
            p.update(changes)
    return data


def without_parameter(data: dict[str, Any], name: str) -> dict[str, Any]:
    data["parameters"] = [p for p in data["parameters"] if p["name"] != name]
    return data


def refusal(data: Any) -> DefinitionError:
    with pytest.raises(DefinitionError) as info:
        VesselDefinition.from_json(data)
    assert isinstance(info.value, ShipsError) and info.value.kind == "invalid"
    return info.value


def test_an_unknown_family_or_option_is_refused_naming_it() -> None:
    err = refusal({**definition_json(), "family": "steam_engine"})
    assert err.field == "family" and "steam_engine" in str(err) and err.allowed == tuple(REGISTRY)
    err = refusal({**definition_json(), "options": {"rudder": "rpmm"}})
    assert err.field == "options.rudder" and "no option" in str(err)
    err = refusal({**definition_json("naval_vessel"), "options": {"coefficients": "imperial"}})
    assert err.field == "options.coefficients" and err.allowed == ("prime", "dimensional")
    data = definition_json("container_son_nomoto")
    data["options"]["published_linear_model"]["M"] = [[1.0, 2.0], [3.0, 4.0]]
    assert refusal(data).field == "options.published_linear_model.M"
    assert refusal({**definition_json(), "dof": 4}).field == "dof"
    assert refusal({**definition_json(), "hull_style": "galleon"}).field == "hull_style"
    assert refusal({**definition_json(), "colour": "red"}).field == "colour"
    assert refusal({k: v for k, v in definition_json().items() if k != "name"}).field == "name"
    assert refusal({**definition_json(), "min_speed_fraction": "fast"}).field == "min_speed_fraction"
    assert refusal([1, 2]).field == ""


def test_a_missing_or_unknown_parameter_is_refused_naming_it() -> None:
    err = refusal(without_parameter(definition_json(), "m_x"))
    assert err.field == "parameters.m_x" and "needs the parameters m_x" in str(err)
    # the naval vessel's two rudders need their lift slope; its dimensional hull does not need Y_duu otherwise
    assert refusal(without_parameter(definition_json("naval_vessel"), "Y_duu")).field == "parameters.Y_duu"
    data = definition_json()
    data["parameters"].append({"name": "X_uu", "value": 0.01})  # a force term, but the MMG has no series
    err = refusal(data)
    assert err.field == "parameters.X_uu" and "has no parameter X_uu" in str(err)
    data = definition_json("naval_vessel")
    data["parameters"].append({"name": "N_rrr", "value": -1e6})  # a series term: admitted, and it acts
    assert VesselDefinition.from_json(data).table["N_rrr"].value == -1e6
    data = definition_json("naval_vessel")
    data["parameters"].append({"name": "N_foo", "value": 1.0})
    assert refusal(data).field == "parameters.N_foo"
    data = definition_json()
    data["parameters"].append(copy.deepcopy(data["parameters"][0]))
    assert refusal(data).field == "parameters.L_pp" and "twice" in str(refusal(data))
    assert refusal({**definition_json(), "parameters": []}).field == "parameters"
    assert refusal(with_parameter(definition_json(), "T", colour="red")).field == "parameters.T.colour"


def test_a_value_outside_its_range_or_not_a_number_is_refused_naming_it() -> None:
    err = refusal(with_parameter(definition_json(), "L_pp", value=-7.0))
    assert err.field == "parameters.L_pp.value" and "must be > 0 m" in str(err)
    assert refusal(with_parameter(definition_json(), "t_P", value=1.0)).field == "parameters.t_P.value"
    assert refusal(with_parameter(definition_json(), "Y_v", value="big")).field == "parameters.Y_v.value"
    assert refusal(with_parameter(definition_json(), "Y_v", value=None)).field == "parameters.Y_v.value"
    data = with_parameter(definition_json(), "A_R", admissible={"minimum": 1.0, "maximum": 0.0})
    assert refusal(data).field == "parameters.A_R.admissible"
    # a derived value outside its range: the table names the derived parameter
    data = with_parameter(definition_json(), "m", derived="-rho * displacement")
    assert refusal(data).field == "parameters.m"


def test_a_derived_formula_that_does_not_parse_or_reads_an_unknown_name_is_refused() -> None:
    for formula, said in (
        ("rho *", "does not parse"),
        ("rho.real * displacement", "attribute"),
        ("__import__('os').getcwd()", "not a function"),
        ("exec('1')", "not a function"),
        ("rho[0]", "subscript"),
        ("rho if rho else displacement", "not admitted"),
        ("'rho'", "only numbers"),
    ):
        err = refusal(with_parameter(definition_json(), "m", derived=formula))
        assert err.field == "parameters.m.derived" and said in str(err), (formula, str(err))
    err = refusal(with_parameter(definition_json(), "m", derived="rho * volume"))
    assert err.field == "parameters.m.derived" and "volume, which is no parameter" in str(err)
    err = refusal(with_parameter(definition_json(), "m", derived="rho * I_zG"))  # I_zG comes after m
    assert err.field == "parameters.m.derived" and "listed after it" in str(err)


def test_a_derived_value_may_be_left_out_and_is_the_formula_s() -> None:
    data = definition_json()
    for p in data["parameters"]:
        if p["name"] in ("m", "I_zG"):
            del p["value"]
    loaded = VesselDefinition.from_json(data)
    assert [p.value for p in loaded.parameters] == [p.value for p in VESSELS["kvlcc2_l7"].table]


# The Python functions the formulas replaced (the vessel modules' lambdas), operation for operation.
LAMBDAS = {
    "KM - KB": lambda p: p["KM"] - p["KB"],
    "rho * displacement": lambda p: p["rho"] * p["displacement"],
    "2 * pi * rho * C_L * A_r * V_av2_ratio / (4 * radians(delta_stall))": lambda p: (
        2 * math.pi * p["rho"] * p["C_L"] * p["A_r"] * p["V_av2_ratio"] / (4 * math.radians(p["delta_stall"]))
    ),
    "delta_pb / delta_dot_max": lambda p: p["delta_pb"] / p["delta_dot_max"],
    "0.33 * m": lambda p: 0.33 * p["m"],
    "-0.325 * rho * g * displacement": lambda p: -0.325 * p["rho"] * p["g"] * p["displacement"],
    "m": lambda p: p["m"],
    "T1 + T2 - T3": lambda p: p["T1"] + p["T2"] - p["T3"],
    "m * (k_zz * L_pp) ** 2": lambda p: p["m"] * (p["k_zz"] * p["L_pp"]) ** 2,
}


def test_every_built_in_formula_is_bit_identical_to_the_python_it_replaced() -> None:
    formulas = {p.derived.text for v in VESSELS.values() for p in v.table if p.derived is not None}
    assert formulas == set(LAMBDAS)
    rng = random.Random(25)
    for text, function in LAMBDAS.items():
        formula = Formula(text)
        for _ in range(2000):
            values = {n: rng.uniform(-1e3, 1e3) * 10.0 ** rng.randint(-8, 8) for n in formula.names}
            assert formula(values).hex() == float(function(values)).hex(), (text, values)


def test_the_evaluator_admits_arithmetic_and_the_listed_functions_only() -> None:
    f = Formula("sqrt(a) + radians(b) * pi - c ** 2 / +d")
    assert f.names == ("a", "b", "c", "d")
    assert f({"a": 4.0, "b": 180.0, "c": 3.0, "d": 2.0}) == 2.0 + math.pi * math.pi - 4.5
    assert Formula("a / b")({"a": 1.0, "b": 0.0}) == math.inf  # refused by the table, naming b, not raised
    with pytest.raises(KeyError):
        Formula("a * b")({"a": 1.0})
    with pytest.raises(OverflowError):
        Formula("9 ** 9 ** 9")({})  # floats: an int tower would not end
    for text in (
        "a.b",
        "a.__class__",
        "open('x')",
        "sqrt(a, b)",
        "sqrt(x=a)",
        "sqrt",
        "(lambda: 1)()",
        "[a]",
        "a < b",
        "a and b",
        "a % b",
        "a // b",
        "~a",
        "True",
        "1e999",
        "",
        "a; b",
        "a = 1",
        "f'{a}'",
    ):
        with pytest.raises(ValueError):
            Formula(text)


def test_a_family_declares_its_required_parameters() -> None:
    for name, family in REGISTRY.items():
        assert get_family(name) is family
        required = family.required(family.with_defaults({}))
        assert {"L_pp", "U_nom", "delta_max", "delta_dot_max", "T_delta"} <= set(required)
        assert len(set(required)) == len(required)
    for v in VESSELS.values():
        assert v.definition is not None
        family = get_family(v.family)
        assert set(family.required(v.definition.options)) <= set(v.table.names)


def test_the_vessel_summary_names_the_family() -> None:
    from backend.api.convert.vessels import vessel_summary

    for vessel in VESSELS.values():
        assert vessel.definition is not None
        assert vessel_summary(vessel).family == vessel.family == vessel.definition.family


def test_a_series_term_a_definition_leaves_out_is_zero_in_the_run_and_in_the_analytic_model() -> None:
    data = definition_json("naval_vessel")
    zeros = [
        p["name"] for p in data["parameters"] if p["value"] == 0.0 and p["name"].startswith(("Y", "K", "N"))
    ]
    zeros = [n for n in zeros if n[2:] and not n.endswith("dot")]
    assert {"Y_phi", "N_phi", "Y_p"} <= set(zeros)
    for name in zeros:
        data = without_parameter(data, name)
    boat = Vessel.from_definition(VesselDefinition.from_json(data))
    naval = VESSELS["naval_vessel"]
    assert len(boat.table) == len(naval.table) - len(zeros)
    a = simulate.simulate(boat, commands.Step(10 * DEG), duration=30.0)
    b = simulate.simulate(naval, commands.Step(10 * DEG), duration=30.0)
    np.testing.assert_allclose(a.series["psi"], b.series["psi"], rtol=1e-12, atol=1e-15)
    for method in ("analytic", "numeric"):
        la = linearize.linearize(boat, dict(boat.table.published), 8.0, method)
        lb = linearize.linearize(naval, dict(naval.table.published), 8.0, method)
        np.testing.assert_allclose(la.A, lb.A, rtol=1e-12, atol=1e-15)


def test_the_p_and_b_options_combine_and_only_the_published_pairs_have_an_analytic_model() -> None:
    data = definition_json("naval_vessel")
    data["options"] = {"coefficients": "dimensional", "rudder": "rpmm"}  # Y_duu: a series term (Y δ u u)
    for name in ("A_r", "C_L", "delta_stall", "V_av2_ratio", "l_x", "l_y", "l_z", "theta_tilt"):
        data = without_parameter(data, name)
    data = with_parameter(data, "Y_duu", derived=None, value=2 * 3504.4)
    ship = Vessel.from_definition(VesselDefinition.from_json(data))
    assert ship.analytic is None and linearize.available_methods(ship) == ("numeric",)
    assert ship.equations == rpmm4.equations(prime=False, two_rudders=False)
    assert docs.NAVAL_RUDDER in VESSELS["naval_vessel"].equations and docs.NAVAL_RUDDER not in ship.equations
    result = simulate.simulate(ship, commands.Step(10 * DEG), duration=60.0)
    assert result.status == "ok" and result.series["psi"][-1] < -0.1  # a port turn, from the series' Y_duu
