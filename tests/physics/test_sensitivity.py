"""The sensitivity study of P&B section 8.2: J of eqs. (57)-(58), the batch against single runs, the
ranking of (59), the Tables 1-2 layout, diverged runs and the study's checks.

``pytest -s`` prints the naval vessel's rankings under both tests (docs/sensitivity.md quotes them).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from backend.ships import commands, sensitivity, simulate
from backend.ships.vessels import VESSELS, get_vessel

NAVAL = get_vessel("naval_vessel")
# P&B Table 1's rows (its fourth row, printed K_{r|v|}, is N_r|v|: docs/sensitivity.md)
TABLE_1_ROWS = {
    "N_|u|v", "N_|u|r", "N_r|r|", "N_r|v|", "N_phi|uv|", "N_phiu|r|", "N_phiu|u|",
    "K_|u|v", "K_ur", "K_v|v|", "K_v|r|", "K_r|v|", "K_phi|uv|", "K_phi|ur|", "K_phiuu", "K_|u|p",
    "K_p|p|", "K_p", "K_phiphiphi",
    "Y_|u|v", "Y_ur", "Y_v|v|", "Y_v|r|", "Y_r|v|", "Y_phi|uv|", "Y_phi|ur|", "Y_phiuu",
}  # fmt: skip
EQ_59 = {"N_|u|v", "N_|u|r", "N_r|v|", "K_|u|v", "K_ur", "Y_|u|v", "Y_ur"}


@pytest.fixture(scope="module")
def naval_default() -> sensitivity.StudyResult:
    return sensitivity.run_study(sensitivity.plan(NAVAL))


def _direct_j(perturbed: dict[str, np.ndarray], nominal: dict[str, np.ndarray]) -> tuple[float, float]:
    """Eqs. (57)-(58) written out with numpy, independently of the module."""

    def energy(s: dict[str, np.ndarray], a: str, b: str) -> float:
        return float(np.sum(s[a] ** 2 + s[b] ** 2))

    def j(a: str, b: str) -> float:
        base = energy(nominal, a, b)
        return abs(100.0 * (energy(perturbed, a, b) - base) / base)

    return j("p", "phi"), j("v", "r")


def test_default_parameters_are_table_1_rows_for_the_naval_vessel() -> None:
    names = sensitivity.default_parameters(NAVAL)
    assert len(names) == 27 and set(names) == TABLE_1_ROWS


@pytest.mark.parametrize("vessel", list(VESSELS.values()), ids=lambda v: v.id)
def test_default_parameters_are_nonzero_lateral_hydrodynamic_coefficients(vessel: object) -> None:
    v = VESSELS[vessel.id]  # type: ignore[attr-defined]
    names = sensitivity.default_parameters(v)
    assert names
    for name in names:
        p = v.table[name]
        assert p.group == "hydrodynamic" and name[0] in "YKN" and v.table.published[name] != 0.0
    if v.id == "container_rpmm":
        assert len(names) > 27  # the container's Table 6 has more


def test_j_is_exactly_zero_for_a_zero_change() -> None:
    study = sensitivity.plan(NAVAL, ["N_|u|r", "K_p", "Y_ur"], [0.0, 10.0])
    result = sensitivity.run_study(study)
    zero = [r for r in result.rows if r.change_percent == 0.0]
    assert len(zero) == 6
    for r in zero:
        assert r.status == "ok" and r.J_roll == 0.0 and r.J_steering == 0.0
    assert all(r.J_roll and r.J_steering for r in result.rows if r.change_percent == 10.0)


def test_j_from_the_batch_equals_j_from_single_runs() -> None:
    cases = [("N_|u|r", -50.0), ("K_p", 10.0), ("Y_|u|v", 50.0), ("N_phiu|u|", -10.0)]
    study = sensitivity.plan(NAVAL, [n for n, _ in cases], [-50.0, -10.0, 10.0, 50.0])
    rows = {(r.parameter, r.test, r.change_percent): r for r in sensitivity.run_study(study).rows}
    for test, command in (
        ("step", commands.Step(math.radians(10))),
        ("chirp", commands.Chirp(math.radians(5), 10.0, 6.0, 150.0)),
    ):
        nominal = simulate.simulate(NAVAL, command).series
        for name, change in cases:
            single = simulate.simulate(NAVAL, command, scales={name: 1 + change / 100}).series
            j_roll, j_steering = _direct_j(single, nominal)
            row = rows[(name, test, change)]
            assert row.J_roll == pytest.approx(j_roll, rel=1e-9, abs=0.0), (name, test)
            assert row.J_steering == pytest.approx(j_steering, rel=1e-9, abs=0.0), (name, test)


def test_j_definition_against_numpy_on_constructed_series() -> None:
    rng = np.random.default_rng(7)
    nominal = {k: rng.normal(size=200) for k in ("p", "phi", "v", "r")}
    perturbed = {k: 1.3 * a + 0.01 for k, a in nominal.items()}
    roll0, steer0 = sensitivity.sums(nominal)
    roll1, steer1 = sensitivity.sums(perturbed)
    assert roll0 == pytest.approx(np.sum(nominal["p"] ** 2) + np.sum(nominal["phi"] ** 2), rel=1e-14)
    j_roll, j_steering = _direct_j(perturbed, nominal)
    assert sensitivity.relative_change(roll1, roll0) == pytest.approx(j_roll, rel=1e-12)
    assert sensitivity.relative_change(steer1, steer0) == pytest.approx(j_steering, rel=1e-12)
    # scaling every channel by 1.3 (offset aside) raises each energy by about 69 %
    assert j_roll == pytest.approx(69.0, abs=2.0)
    # a series that shrinks gives a negative change; J is its modulus
    assert sensitivity.relative_change(1.0, 4.0) == -75.0
    assert sensitivity.relative_change(1.0, 0.0) is None  # no nominal energy: J undefined
    assert sensitivity.sums({"v": np.ones(3), "r": np.ones(3)}) == (None, 6.0)  # no roll channels


def _print_ranking(result: sensitivity.StudyResult, test: str) -> None:
    print(f"\nnaval vessel, test {test}: rank parameter J_roll(+-50, +-10) J_steering(+-50, +-10)")
    for s in result.summary:
        if s.test == test and s.rank <= 12:
            c50, c10 = s.columns
            print(
                f"  {s.rank:2d} {s.parameter:11s} {c50.J_roll:7.3g} {c10.J_roll:7.3g} "
                f"{c50.J_steering:7.3g} {c10.J_steering:7.3g}"
            )


def test_naval_test_1_most_influential_are_those_of_eq_59(naval_default: sensitivity.StudyResult) -> None:
    _print_ranking(naval_default, "step")
    ranked = [s for s in naval_default.summary if s.test == "step"]
    assert [s.rank for s in ranked] == list(range(1, 28))
    assert {s.parameter for s in ranked[:7]} == EQ_59
    # the report's "one order of magnitude bigger than the rest": rank 7 vs the median rank
    assert ranked[6].influence is not None and ranked[13].influence is not None
    assert ranked[6].influence > 3 * ranked[13].influence
    # Table 1's largest entries: N_|u|r +-50 % J_roll 200, Y_|u|v J_steering 100 (ours: 191, 99.5)
    top = {s.parameter: s for s in ranked}
    assert top["N_|u|r"].columns[0].J_roll == pytest.approx(200, rel=0.1)
    assert top["Y_|u|v"].columns[0].J_steering == pytest.approx(100, rel=0.1)


def test_naval_test_2_k_p_and_n_u_r_lead(naval_default: sensitivity.StudyResult) -> None:
    _print_ranking(naval_default, "chirp")
    ranked = [s.parameter for s in naval_default.summary if s.test == "chirp"]
    # section 8.2: at high frequency N_|u|r is still significant and K_p is, to roll and to steering
    assert ranked[:2] == ["K_p", "N_|u|r"]
    kp = next(s for s in naval_default.summary if s.test == "chirp" and s.parameter == "K_p")
    assert kp.columns[0].J_roll == pytest.approx(46, rel=0.15)  # Table 2: 46


def test_summary_has_the_tables_1_2_layout(naval_default: sensitivity.StudyResult) -> None:
    rows = {(r.test, r.parameter, r.change_percent): r for r in naval_default.rows}
    assert len(naval_default.rows) == 2 * 27 * 4 and len(naval_default.summary) == 2 * 27
    for s in naval_default.summary:
        assert [c.magnitude for c in s.columns] == [50.0, 10.0]
        for c in s.columns:
            minus, plus = rows[(s.test, s.parameter, -c.magnitude)], rows[(s.test, s.parameter, c.magnitude)]
            assert (c.J_roll_minus, c.J_roll_plus) == (minus.J_roll, plus.J_roll)
            assert (c.J_steering_minus, c.J_steering_plus) == (minus.J_steering, plus.J_steering)
            assert c.J_roll == max(minus.J_roll or 0.0, plus.J_roll or 0.0)
            assert c.J_steering == max(minus.J_steering or 0.0, plus.J_steering or 0.0)
            assert minus.roll_change is not None and abs(minus.roll_change) == minus.J_roll
    for test in ("step", "chirp"):
        influence = [s.influence or 0.0 for s in naval_default.summary if s.test == test]
        assert influence == sorted(influence, reverse=True)
    roll_ranked = sensitivity.summarize(
        naval_default.study, naval_default.rows, rank_by="roll"
    )  # by J_roll alone
    step_roll = [s.columns[0].J_roll or 0.0 for s in roll_ranked if s.test == "step"]
    assert step_roll == sorted(step_roll, reverse=True)


def test_chunked_study_gives_the_same_rows(naval_default: sensitivity.StudyResult) -> None:
    study = sensitivity.plan(NAVAL, ["N_|u|r", "K_p", "Y_ur"], [-50.0, 10.0])
    chunks = list(sensitivity.iter_study(study, max_chunk_runs=3))
    assert len(chunks) == 2 * math.ceil(7 / 3)
    assert sum(c.runs for c in chunks) == study.n_runs == 14
    assert [c.baseline is not None for c in chunks] == [True, False, False] * 2
    rows = [r for c in chunks for r in c.rows]
    whole = {(r.test, r.parameter, r.change_percent): r for r in naval_default.rows}
    for r in rows:
        assert r == whole[(r.test, r.parameter, r.change_percent)]


def test_diverged_run_has_no_j_and_says_why() -> None:
    # g at 1 % takes 99 % of the restoring moment rho g nabla GZ: the ship capsizes in the step; the study
    # goes on
    result = sensitivity.run_study(sensitivity.plan(NAVAL, ["g", "K_p"], [-99.0], ["step"]))
    g, k_p = result.rows
    assert g.status == "diverged" and g.J_roll is None and g.J_steering is None
    assert g.message and "capsized" in g.message
    assert k_p.status == "ok" and k_p.J_roll is not None
    first = result.summary[0]
    assert first.parameter == "g" and first.diverged and first.influence is None


def test_diverged_baseline_marks_every_row() -> None:
    result = sensitivity.run_study(sensitivity.plan(NAVAL, ["K_p"], [10.0], ["step"], speed=40.0))
    assert result.baselines[0].status == "diverged" and result.baselines[0].roll_sum is None
    assert result.rows[0].status == "baseline_diverged" and result.rows[0].J_roll is None


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"parameters": ["N_|u|r", "nope"]}, "parameters.1"),
        ({"parameters": []}, "parameters"),
        ({"parameters": ["K_p", "K_p"]}, "parameters.1"),
        ({"changes_percent": []}, "changes_percent"),
        ({"changes_percent": [10.0, -100.0]}, "changes_percent.1"),
        ({"changes_percent": [math.nan]}, "changes_percent.0"),
        ({"changes_percent": [math.inf]}, "changes_percent.0"),
        ({"changes_percent": [5.0, 5.0]}, "changes_percent.1"),
        ({"tests": ["step", "zigzag"]}, "tests.1"),
        ({"tests": []}, "tests"),
        ({"duration": 0.0}, "duration"),
        ({"sample_time": 200.0}, "sample_time"),
        ({"speed": -1.0}, "speed"),
        ({"changes_percent": [float(c) for c in range(1, 400)]}, "parameters"),  # 21 548 runs
        ({"duration": 20000.0}, "duration"),  # 218 runs x 200 000 steps
    ],
)
def test_plan_rejects_bad_settings_naming_the_field(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(sensitivity.StudyError) as err:
        sensitivity.plan(NAVAL, **kwargs)  # type: ignore[arg-type]
    assert err.value.field == field
    if field == "parameters.1" and "nope" in str(err.value):
        assert "N_|u|r" in err.value.allowed and "valid names" in str(err.value)


def test_plan_counts_runs_and_steps() -> None:
    study = sensitivity.plan(NAVAL)
    assert study.n_runs == 2 * (1 + 27 * 4) == 218
    assert study.samples_per_run == 1501 and study.steps_per_run == 1500
    assert sensitivity.plan(NAVAL, sample_time=0.5).steps_per_run == 1500  # 300 samples x 5 sub-steps
