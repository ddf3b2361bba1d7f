"""A ship from its main particulars (backend/ships/particulars): the regressions against the papers' and the
tanks' numbers, the definitions' round trip, refusals and warnings, and the linear model against MSS
clarke83.m under GNU Octave (docs/own-ship.md)."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from backend.ships import integrate, simulate
from backend.ships.commands import Step
from backend.ships.errors import DefinitionError
from backend.ships.families import FAMILIES, MMG4, family_of, sway_yaw
from backend.ships.linearize import numeric
from backend.ships.manoeuvres import registry, runs
from backend.ships.particulars import (
    Particulars,
    bseries,
    from_particulars,
    linear_definition,
    mmg_definition,
)
from backend.ships.particulars import regressions as reg
from backend.ships.vessels import Vessel, VesselDefinition, get_vessel

MSS = Path(__file__).resolve().parents[1] / "fixtures" / "mss"
OCTAVE = shutil.which("octave-cli")

# KVLCC2 (Yasukawa & Yoshimura 2015 Table 1; SIMMAN's propeller: P/D 0.721, A_E/A_0 0.431, 4 blades)
KVLCC2 = dict(
    length_m=320.0,
    beam_m=58.0,
    draught_m=20.8,
    block_coefficient=0.810,
    lcg_m=11.2,
    yaw_gyration_radius_m=80.0,
    gm_m=5.71,
    speed_m_s=7.97,
    rudder_area_m2=112.5,
    rudder_height_m=15.8,
    propeller_diameter_m=9.86,
    pitch_ratio=0.721,
    blade_area_ratio=0.431,
    blades=4,
    rudder_rate_deg_s=2.3191032749750495,  # the built-in kvlcc2's steering, so that only the model differs
    rudder_time_constant_s=0.6761234037828133,
)

# Son & Nomoto (1981)'s high-speed container ship as Fossen (2011) 7.4.1 gives it (the built-in
# container_son_nomoto's particulars): C_b = nabla / (L B d), k_zz = L sqrt(I'_z / m'), the rudder's span from
# its area and aspect ratio, trim d_A - d_F; the built-in's steering (10 deg limit), so only the model differs
SON_NOMOTO = dict(
    length_m=175.0,
    beam_m=25.4,
    draught_m=8.5,
    block_coefficient=21222.0 / (175.0 * 25.4 * 8.5),
    lcg_m=0.0,
    yaw_gyration_radius_m=175.0 * math.sqrt(0.000456 / 0.00792),
    gm_m=0.3,
    speed_m_s=7.0,
    rudder_area_m2=33.0376,
    rudder_height_m=math.sqrt(1.8219 * 33.0376),
    rudder_aspect_ratio=1.8219,
    propeller_diameter_m=6.533,
    trim_m=1.0,
    max_rudder_deg=10.0,
    rudder_rate_deg_s=5.0,
    rudder_time_constant_s=1.0,
)


# the roll DOF's inputs, given (no default taken): KVLCC2's KG (SIMMAN 2008's particulars: 18.6 m above the
# keel); a roll period and damping ratio of RudderLab's choice, only so that no warning is due
ROLL_GIVEN = {"kg_m": 18.6, "roll_period_s": 15.0, "roll_damping_ratio": 0.05}


@pytest.fixture(scope="module")
def kvlcc2_regression() -> tuple[VesselDefinition, list[str]]:
    return mmg_definition(Particulars(**KVLCC2), "KVLCC2 from particulars")


def test_refusals_name_the_particular_and_its_range() -> None:
    cases = {
        "beam_m": (400.0, "length_m = 320"),
        "block_coefficient": (1.2, "(0, 1)"),
        "speed_m_s": (0.0, "> 0 m/s"),
        "length_m": (-1.0, "> 0 m"),
        "propeller_diameter_m": (25.0, "draught_m = 20.8"),
        "lcg_m": (200.0, "(-160, 160)"),
    }
    for name, (value, allowed) in cases.items():
        with pytest.raises(DefinitionError) as err:
            Particulars(**{**KVLCC2, name: value})
        assert err.value.field == f"particulars.{name}" and allowed in str(err.value), str(err.value)
    with pytest.raises(DefinitionError) as err:
        Particulars(**{**KVLCC2, "gm_m": math.nan})
    assert err.value.field == "particulars.gm_m"
    with pytest.raises(DefinitionError) as err:
        Particulars.from_json({**KVLCC2, "funnel_m": 3.0})
    assert err.value.field == "particulars.funnel_m" and "length_m" in err.value.allowed
    with pytest.raises(DefinitionError) as err:
        from_particulars("abkowitz", KVLCC2, "x")
    assert err.value.field == "model" and err.value.allowed == ("mmg", "linear")
    data = dict(KVLCC2)
    del data["beam_m"]
    with pytest.raises(DefinitionError) as err:
        Particulars.from_json(data)
    assert err.value.field == "particulars.beam_m"


def test_a_particular_outside_a_regression_range_is_a_warning_naming_it() -> None:
    _, warnings = mmg_definition(Particulars(**{**KVLCC2, "pitch_ratio": 1.6}), "coarse pitch")
    assert any("pitch_ratio 1.6" in w and "Wageningen B-series range [0.5, 1.4]" in w for w in warnings)
    _, warnings = mmg_definition(Particulars(**{**KVLCC2, "beam_m": 30.0}), "slender")  # L/B 10.7
    assert any("L/B 10.7" in w and "Holtrop & Mennen (1982) range [3.9, 9.5]" in w for w in warnings)
    _, warnings = mmg_definition(Particulars(**{k: v for k, v in KVLCC2.items() if k != "blades"}), "no Z")
    assert any(w.startswith("propeller:") for w in warnings)
    _, warnings = from_particulars("mmg", {**KVLCC2, "trim_m": 1.0}, "trimmed")
    assert any(w.startswith("trim: Kijima et al. (1990)") for w in warnings)
    # KVLCC2 is fuller than Y&M's database (C_b 0.51-0.65, their p. 9)
    windage = {"depth_m": 30.0, "frontal_area_m2": 1330.0, "lateral_area_m2": 3870.0}  # nothing estimated
    (warning,) = mmg_definition(Particulars(**KVLCC2, **windage, **ROLL_GIVEN), "k")[1]
    assert warning.startswith("C_b 0.81 not in [0.51, 0.65]") and "Yoshimura & Masumoto (2012)" in warning
    inside = {"length_m": 150.0, "beam_m": 25.0, "draught_m": 8.5, "block_coefficient": 0.62, "lcg_m": -1.0}
    inside |= {
        "yaw_gyration_radius_m": 37.5,
        "speed_m_s": 8.0,
        "rudder_height_m": 7.0,
        "propeller_diameter_m": 6.0,
    }
    inside |= {"depth_m": 12.0, "frontal_area_m2": 420.0, "lateral_area_m2": 1900.0, **ROLL_GIVEN}
    assert mmg_definition(Particulars(**{**KVLCC2, **inside, "rudder_area_m2": 25.0}), "feeder")[1] == []


def test_yoshimura_masumoto_against_the_seiun_maru_set() -> None:
    """The Seiun Maru coefficients that nikpau/mmgdynamics lists as Y&M (2012)'s (L 105 m, B 17.91 m,
    d 5.966 m, C_b 0.508, m'_x 0.0087): the formulas reproduce these to their printed digits (its X'_vr and
    N'_vrr have the other sign of the beta convention, and its Y'_v, N'_r, X'_vvvv, Y'_vvv, N'_rrr, X'_rr
    differ: docs/own-ship.md)."""
    seiun = {"length_m": 105.0, "beam_m": 17.91, "draught_m": 5.966, "block_coefficient": 0.508}
    seiun |= {"lcg_m": -2.249, "yaw_gyration_radius_m": 26.25, "rudder_height_m": 5.0}
    p = Particulars(**{**KVLCC2, **seiun, "rudder_area_m2": 13.405, "propeller_diameter_m": 4.7})
    h = reg.hull(p, m_x=0.0087, m_y=0.1576)
    published = {
        "X_vv": -0.0804,
        "Y_r": 0.052,
        "Y_vvr": -0.75,
        "Y_vrr": -0.8599,
        "Y_rrr": -0.051,
        "N_v": -0.1136,
        "N_vvv": -0.3095,
        "N_vvr": -0.6257,
    }
    for name, value in published.items():
        assert h[name].value == pytest.approx(value, abs=6e-4), name
    assert reg.propulsion(p)["w_P0"].value == pytest.approx(0.204, abs=1e-12)


def test_kvlcc2_particulars_through_the_regressions(
    kvlcc2_regression: tuple[VesselDefinition, list[str]],
) -> None:
    """Against Y&Y's captive-test KVLCC2 (the built-in kvlcc2): the signs and rough magnitudes the
    regressions' papers claim, not the code's own output (the full table, % each: docs/own-ship.md)."""
    d, _ = kvlcc2_regression
    got = d.table.published
    tank = get_vessel("kvlcc2").table.published
    for name in ("Y_v", "N_v", "N_r"):  # Kijima's linear derivatives: the damping signs, within 35 %
        assert got[name] < 0.0 and got[name] == pytest.approx(tank[name], rel=0.35), name
    assert 0.0 < got["Y_r"] == pytest.approx(tank["Y_r"], rel=0.35)
    assert got["m_y"] == pytest.approx(tank["m_y"], rel=0.15)  # Clarke's added masses
    assert got["J_z"] == pytest.approx(tank["J_z"], rel=0.2)
    assert got["t_P"] == pytest.approx(tank["t_P"], rel=0.05)  # Holtrop & Mennen
    assert got["w_P0"] == pytest.approx(tank["w_P0"], rel=0.15)  # Taylor
    for name in (
        "epsilon",
        "kappa",
        "t_R",
    ):  # Y&M's interaction coefficients, for a tanker outside their data
        assert got[name] == pytest.approx(tank[name], rel=0.15), name
    assert got["Y_vvv"] < 0.0 and got["Y_vrr"] < 0.0  # the nonlinear sway damping


def test_b_series_quadratic_against_the_kvlcc2_propeller() -> None:
    """The B-series at KVLCC2's propeller against its tested open-water curve (Y&Y's k_0, k_1, k_2)."""
    k0, k1, k2, err = bseries.quadratic(0.721, 0.431, 4)
    assert err < 0.01
    j = np.linspace(0.0, 0.6, 61)
    tank = 0.2931 - 0.2753 * j - 0.1385 * j * j
    assert np.max(np.abs(k0 + k1 * j + k2 * j * j - tank)) < 0.02
    # K_T falls to 0 at J_0, and the fit's own zero is within the fit error of it
    j0 = bseries.zero_thrust_advance(0.721, 0.431, 4)
    assert abs(k0 + k1 * j0 + k2 * j0 * j0) <= err


def test_the_definition_round_trips_through_json_and_runs_bit_identically(
    kvlcc2_regression: tuple[VesselDefinition, list[str]],
) -> None:
    d, _ = kvlcc2_regression
    lin, _ = linear_definition(Particulars(**KVLCC2), "KVLCC2 linear")
    for definition in (d, lin):
        text = json.dumps(definition.to_json())
        again = VesselDefinition.from_json(json.loads(text))
        assert json.dumps(again.to_json()) == text
        a, b = Vessel.from_definition(definition), Vessel.from_definition(again)
        assert family_of(a.rhs) in FAMILIES.values()  # an existing kernel branch: nothing compiles per ship
        cmd = Step(angle=math.radians(20.0), start=5.0)
        ra = simulate.simulate(a, cmd, duration=120.0, sample_time=1.0)
        compiled = (integrate.run.signatures, integrate.run_batch.signatures)
        rb = simulate.simulate(b, cmd, duration=120.0, sample_time=1.0)
        assert (integrate.run.signatures, integrate.run_batch.signatures) == compiled
        assert all(np.array_equal(ra.series[k], rb.series[k]) for k in ra.series)
        assert ra.series["psi"][-1] < -0.1  # delta > 0 turns to port: the heading falls (SNAME axes)
    # the MMG ships from particulars are of the 4-DOF family mmg4; another one (other particulars, other
    # roll inputs) runs on the kernels the first compiled: the kernels take numbers
    assert family_of(Vessel.from_definition(d).rhs) == MMG4
    other, _ = mmg_definition(
        Particulars(**SON_NOMOTO, kg_m=9.5, roll_period_s=18.0, roll_damping_ratio=0.08), "another"
    )
    compiled = (integrate.run.signatures, integrate.run_batch.signatures)
    res = simulate.simulate(Vessel.from_definition(other), Step(angle=math.radians(10.0)), duration=60.0)
    assert (integrate.run.signatures, integrate.run_batch.signatures) == compiled
    assert res.status == "ok" and res.series["phi"][10] < 0.0  # the rudder's inward heel at first


def test_the_propeller_runs_at_the_self_propulsion_point_of_the_service_speed(
    kvlcc2_regression: tuple[VesselDefinition, list[str]],
) -> None:
    d, _ = kvlcc2_regression
    res = simulate.simulate(Vessel.from_definition(d), Step(angle=0.0), duration=300.0)
    assert res.series["u"][-1] == pytest.approx(KVLCC2["speed_m_s"], rel=1e-9)
    assert any("1.154 rps" in n for n in d.notes)


def test_manoeuvres_beside_the_built_in_kvlcc2_and_the_tank(
    kvlcc2_regression: tuple[VesselDefinition, list[str]],
) -> None:
    """35 deg turns and 10/10, 20/20 zig-zags (docs/own-ship.md's table). The issue expects about 20 % from
    MARIN's free-running KVLCC2 on the turning circle (tactical diameter 3.07 L port, 3.33 L starboard,
    docs/kvlcc2.md); measured +29 % and +19 % (3.95 L), asserted within 30 %."""
    d, _ = kvlcc2_regression
    setup = runs.Setup(Vessel.from_definition(d))
    L = 320.0
    for side, marin in (("port", 3.07), ("starboard", 3.33)):
        t: Any = registry.run("turning_circle", setup, side=side).measured
        assert t is not None and t.tactical_diameter is not None
        assert t.tactical_diameter / L == pytest.approx(marin, rel=0.3)
    z: Any = registry.run("zigzag", setup, side="port").measured
    assert z is not None and 0.0 < math.degrees(z.overshoots[0].angle) < 20.0  # IMO's 10/10 limit at L/V 40 s


def test_son_nomotos_container_ship_through_the_regressions() -> None:
    """The second validation ship (docs/own-ship.md, "A second ship"): its particulars through the MMG
    regressions against Son & Nomoto's captive-test set (the built-in container_son_nomoto, prime over
    1/2 rho L^2 U^2: x L / d into MMG's 1/2 rho L d U^2), and its manoeuvres beside the built-in's. Measured:
    the linear derivatives within 20 %, the 10 deg tactical diameter +21 % (with the roll DOF), the 10/10
    overshoots 0.4 deg and 0.2 deg lower; asserted with some room."""
    d, warnings = mmg_definition(Particulars(**SON_NOMOTO), "Son & Nomoto from particulars")
    assert not any("Yoshimura & Masumoto" in w for w in warnings)  # C_b 0.56: inside their database
    got, tank = d.table.published, get_vessel("container_son_nomoto").table.published
    to_mmg = 175.0 / 8.5
    for name in ("Y_v", "Y_r", "N_v", "N_r", "m_y", "J_z"):
        assert got[name] == pytest.approx(tank[name] * to_mmg, rel=0.25), name
    for mmg_name, sn_name in (("t_P", "t"), ("kappa", "k"), ("epsilon", "epsilon")):
        assert got[mmg_name] == pytest.approx(tank[sn_name], rel=0.1), mmg_name
    L = 175.0
    regression, built_in = (
        runs.Setup(Vessel.from_definition(d)),
        runs.Setup(get_vessel("container_son_nomoto")),
    )
    t: Any = registry.run("turning_circle", regression, side="port").measured
    t_ref: Any = registry.run("turning_circle", built_in, side="port").measured
    assert t.tactical_diameter / L == pytest.approx(t_ref.tactical_diameter / L, rel=0.3)
    z: Any = registry.run("zigzag", regression, side="port").measured
    z_ref: Any = registry.run("zigzag", built_in, side="port").measured
    for mine, theirs in zip(z.overshoots[:2], z_ref.overshoots[:2], strict=True):
        assert math.degrees(mine.angle) == pytest.approx(math.degrees(theirs.angle), abs=1.0)


def test_the_linear_definition_is_its_own_tangent() -> None:
    """The kernel integrates the A, B that the family packs: the numeric Jacobian of the run's right-hand
    side equals the closed form, and the model is Clarke's (course-unstable for KVLCC2's particulars, as
    Clarke's criterion Y'_v (N'_r - m' x'_G) - N'_v (Y'_r - m') < 0 says)."""
    d, _ = linear_definition(Particulars(**KVLCC2), "x")
    vessel = Vessel.from_definition(d)
    values = vessel.table.published
    A, B = vessel.analytic(values, 7.97)  # type: ignore[misc]
    lin = numeric(vessel, values, 7.97)
    assert lin.states == ("v", "r", "psi")
    np.testing.assert_allclose(lin.A, A, rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(lin.B, B, rtol=1e-7, atol=1e-12)
    L = values["L_pp"]
    m = values["m"] / (0.5 * values["rho"] * L**3)
    xg = values["x_G"] / L
    clarke = values["Y_v"] * (values["N_r"] - m * xg) - values["N_v"] * (values["Y_r"] - m)
    assert clarke < 0.0 and np.max(np.linalg.eigvals(A[:2, :2]).real) > 0.0


@pytest.mark.skipif(OCTAVE is None, reason="GNU Octave (octave-cli) is not installed")
def test_clarke83_matrices_equal_mss_under_octave() -> None:
    """M and N(U) over (v, r) of the sway_yaw family equal MSS clarke83.m's to 1e-9 (clarke83.m evaluates N
    at U + 0.001 m/s; the family's C(U), which clarke83.m leaves out, is not part of this comparison)."""
    for case in (
        KVLCC2,
        {
            **KVLCC2,
            "length_m": 140.0,
            "beam_m": 22.5,
            "draught_m": 8.0,
            "block_coefficient": 0.68,
            "lcg_m": -1.5,
            "yaw_gyration_radius_m": 35.0,
            "speed_m_s": 8.5,
            "rudder_area_m2": 22.0,
            "rudder_height_m": 6.5,
            "propeller_diameter_m": 5.2,
        },
    ):
        p = Particulars(**case)
        d, _ = linear_definition(p, "x")
        values = d.table.published
        U = p.speed_m_s
        args = f"{U!r},{p.length_m!r},{p.beam_m!r},{p.draught_m!r},{p.block_coefficient!r}"
        args += f",{p.yaw_gyration_radius_m!r},{p.lcg_m!r}"
        out = subprocess.run(
            [
                OCTAVE,
                "--no-gui",
                "--quiet",
                "--eval",
                f"[M,N]=clarke83({args}); printf('%.17g ', M(2:3,2:3)', N(2:3,2:3)');",
            ],
            cwd=MSS,
            capture_output=True,
            text=True,
            timeout=60,
            check=True,
        ).stdout.split()
        mss = np.array([float(x) for x in out])
        ours = np.concatenate(
            [sway_yaw.mass_matrix(values).ravel(), sway_yaw.damping(values, U + 0.001).ravel()]
        )
        np.testing.assert_allclose(ours, mss, rtol=1e-9, atol=0.0)
