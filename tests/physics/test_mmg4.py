"""The MMG model with roll (family ``mmg4``, ships from main particulars with ``"model": "mmg"``): against
the 3-DOF ``mmg`` family when roll cannot act, the free roll decay against the period and damping it was
given, the steady turn's heel against its static balance computed from the forces at their heights, mirror
symmetry, the hand linearisation against the numeric one, the wind's heel (docs/own-ship.md, "The roll
DOF")."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from backend.ships import linearize, sensitivity, simulate
from backend.ships.commands import Step, ZigZag
from backend.ships.derivative import evaluate
from backend.ships.environment import Environment, Wind
from backend.ships.families import mmg, mmg4
from backend.ships.identification import identify, records
from backend.ships.manoeuvres import registry, runs
from backend.ships.particulars import Particulars, mmg_definition
from backend.ships.vessels import Vessel, VesselDefinition, get_vessel
from tests.physics.test_particulars import KVLCC2

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def definition() -> VesselDefinition:
    return mmg_definition(Particulars(**KVLCC2), "KVLCC2 from particulars")[0]


@pytest.fixture(scope="module")
def ship(definition: VesselDefinition) -> Vessel:
    return Vessel.from_definition(definition)


def three_dof(d: VesselDefinition) -> Vessel:
    """The same ship's table without the roll parameters, as family ``mmg`` (3 DOF)."""
    keep = tuple(p for p in d.parameters if p.name not in mmg4.ROLL_NAMES)
    return Vessel.from_definition(dataclasses.replace(d, family="mmg", dof=3, parameters=keep))


def test_a_particulars_ship_is_4_dof_with_the_heel_channels_the_dashboard_reads(ship: Vessel) -> None:
    assert ship.family == "mmg4" and ship.dof == 4
    assert ship.channels["phi"] == 4 and ship.channels["p"] == 2  # son_nomoto's order, no shaft speed
    assert ship.lateral(ship.table.published) == ("v", "p", "r", "phi", "psi")


@pytest.mark.parametrize("how", ["no heights", "stiff roll"])
def test_with_roll_unable_to_act_the_motion_is_the_3_dof_mmg_familys(
    definition: VesselDefinition, how: str
) -> None:
    """z_H = z_R = 0: no heel moment, phi stays 0 and the runs are the mmg family's (the same arithmetic);
    GM x 1e4 (the roll inertia follows it at the same period): the heel is 1e-4 times as large and the
    surge-sway-yaw motion the 3-DOF one's to 1e-9."""
    four = Vessel.from_definition(definition)
    three = three_dof(definition)
    overrides = {"z_H": 0.0, "z_R": 0.0} if how == "no heights" else {"GM": KVLCC2["gm_m"] * 1e4}
    cmd = Step(angle=35.0 * DEG, start=10.0)
    a = simulate.simulate(four, cmd, duration=600.0, sample_time=1.0, overrides=overrides)
    b = simulate.simulate(three, cmd, duration=600.0, sample_time=1.0)
    assert a.status == b.status == "ok" and b.series["psi"][-1] < -2.0  # a real turn (to port)
    if how == "no heights":
        assert np.all(a.series["phi"] == 0.0) and np.all(a.series["p"] == 0.0)
    else:
        assert 0.0 < np.abs(a.series["phi"]).max() < 1e-5
    for k in ("u", "v", "r", "psi", "north", "east"):
        scale = np.abs(b.series[k]).max()
        np.testing.assert_allclose(a.series[k], b.series[k], rtol=0.0, atol=1e-9 * scale, err_msg=k)


@pytest.mark.parametrize(("period", "zeta"), [(None, None), (11.0, 0.12)])
def test_free_roll_decay_has_the_period_and_damping_it_was_given(
    period: float | None, zeta: float | None
) -> None:
    """Released from 1 deg heel in straight running (no rudder): a damped oscillator, period
    T / sqrt(1 - zeta^2) between up-crossings and logarithmic decrement 2 pi zeta / sqrt(1 - zeta^2)
    between peaks; the defaults (the IMO weather criterion's T, zeta = 0.05) and given values."""
    given: dict[str, Any] = {} if period is None else {"roll_period_s": period, "roll_damping_ratio": zeta}
    d = mmg_definition(Particulars(**KVLCC2, **given), "decay")[0]
    v = Vessel.from_definition(d)
    t_n, z = d.table.published["T_roll"], d.table.published["zeta_roll"]
    if period is None:  # IMO IS Code 2008 2.3.4 written out: C = 0.373 + 0.023 B/d - 0.043 L/100
        c = 0.373 + 0.023 * 58.0 / 20.8 - 0.043 * 3.2
        assert t_n == pytest.approx(2.0 * c * 58.0 / math.sqrt(5.71), rel=1e-12) and z == 0.05
    else:
        assert (t_n, z) == (period, zeta)
    res = simulate.simulate(v, Step(0.0), duration=6.0 * t_n, sample_time=0.02, initial_heel=1.0 * DEG)
    t, phi = res.time, res.series["phi"]
    assert np.abs(res.series["r"]).max() < 1e-12  # roll alone: no hull force without sway or yaw
    up = np.nonzero((phi[:-1] < 0.0) & (phi[1:] >= 0.0))[0]
    crossings = t[up] - phi[up] * (t[up + 1] - t[up]) / (phi[up + 1] - phi[up])
    assert len(crossings) >= 4
    damped = t_n / math.sqrt(1.0 - z * z)
    np.testing.assert_allclose(np.diff(crossings), damped, rtol=2e-3)
    peaks = [i for i in range(1, len(phi) - 1) if phi[i - 1] < phi[i] >= phi[i + 1] and phi[i] > 0.0]
    decrement = np.log(phi[peaks[:-1]] / phi[peaks[1:]])
    np.testing.assert_allclose(decrement, 2.0 * math.pi * z / math.sqrt(1.0 - z * z), rtol=1e-2)


def hull_side_force(values: dict[str, float], u: float, v: float, r: float) -> float:
    """Y_H (N) of Y&Y 2015 eq. (8) written out here: 1/2 rho L d U^2 times the cubic in v', r'."""
    L, d, rho = values["L_pp"], values["T"], values["rho"]
    U = math.hypot(u, v)
    vp, rp = v / U, r * L / U
    c = values
    y = (
        c["Y_v"] * vp
        + c["Y_r"] * rp
        + c["Y_vvv"] * vp**3
        + c["Y_vvr"] * vp**2 * rp
        + c["Y_vrr"] * vp * rp**2
        + c["Y_rrr"] * rp**3
    )
    return 0.5 * rho * L * d * U * U * y


def test_the_steady_turn_heels_outward_by_its_static_balance(ship: Vessel) -> None:
    """35 deg to port: at first the rudder's force, below the CG, heels the ship inward (to port, phi < 0);
    in the steady turn the hull's side force to port, below the CG, heels it outward (to starboard,
    phi > 0), as the 4-DOF son_nomoto container ship does. The static balance with the forces at their
    heights: the sway equation gives Y_R = (m + m_x) u r - Y_H (v_dot = r_dot = 0), the hull's Y_H is
    computed here from the table, and -z_H Y_H - z_R Y_R = rho g nabla GZ(phi)."""
    res = simulate.simulate(ship, Step(angle=35.0 * DEG), duration=4000.0, sample_time=1.0)
    s = {k: res.series[k] for k in res.series}
    assert s["r"][-1] < 0.0 and s["phi"][:60].min() < 0.0 and s["phi"][-1] > 0.0
    assert abs(s["r"][-1] - s["r"][-60]) < 1e-6 * abs(s["r"][-1])  # steady
    values = dict(ship.table.published)
    u, v, r, phi = s["u"][-1], s["v"][-1], s["r"][-1], s["phi"][-1]
    q2 = 0.5 * values["rho"] * values["L_pp"] ** 2 * values["T"]
    m = values["m"]
    y_h = hull_side_force(values, u, v, r)
    y_r = (m + values["m_x"] * q2) * u * r - y_h
    heel_moment = -values["z_H"] * y_h - values["z_R"] * y_r
    gz = (values["GM"] + 0.5 * values["BM"] * math.tan(phi) ** 2) * math.sin(phi)
    assert heel_moment == pytest.approx(values["rho"] * values["g"] * values["displacement"] * gz, rel=1e-4)
    # the other 4-DOF families' sign: delta > 0 (a port turn) heels son_nomoto's container ship to starboard
    sn = simulate.simulate("container_son_nomoto", Step(angle=10.0 * DEG), duration=300.0, sample_time=1.0)
    assert sn.series["r"][-1] < 0.0 and sn.series["phi"][-1] > 0.0


def test_port_and_starboard_rudder_give_mirrored_heel(ship: Vessel) -> None:
    port, starboard = (
        simulate.simulate(ship, Step(angle=a * DEG, start=5.0), duration=400.0, sample_time=1.0)
        for a in (20.0, -20.0)
    )
    assert np.abs(port.series["phi"]).max() > 1e-4
    for k in ("v", "p", "r", "phi", "psi", "east"):
        scale = np.abs(port.series[k]).max()
        np.testing.assert_allclose(port.series[k], -starboard.series[k], rtol=0.0, atol=1e-9 * scale)
    np.testing.assert_allclose(port.series["u"], starboard.series["u"], rtol=1e-12)


def test_the_hand_linearisation_is_the_numeric_one(ship: Vessel) -> None:
    """mmg's sway-yaw rows with the roll row of the forces at their heights (mmg4.analytic) against the
    central-difference Jacobian of the nonlinear model (one gamma_R for both signs: no kink to average)."""
    values = ship.table.published
    speed = KVLCC2["speed_m_s"]
    a = linearize.analytic(ship, values, speed)
    n = linearize.numeric(ship, values, speed)
    assert a.states == n.states == ("v", "p", "r", "phi", "psi")
    for i, state in enumerate(n.states):  # each row to its own scale (m/s^2 and rad/s^2 rows differ)
        scale = float(np.abs(n.A[i]).max())
        np.testing.assert_allclose(a.A[i], n.A[i], rtol=0.0, atol=1e-6 * scale, err_msg=state)
    np.testing.assert_allclose(a.B, n.B, rtol=1e-6, atol=1e-12)
    assert n.A[1, 3] < 0.0 and n.A[3, 1] == 1.0  # the restoring moment; phi_dot = p


def test_a_beam_wind_heels_the_ship_to_leeward_through_its_roll_inertia(ship: Vessel) -> None:
    """A wind on the starboard beam: the accelerations are M^-1 tau with the roll row 1 / (I_xx + J_xx),
    and the wind's side force above the CG heels the ship to port (phi < 0), its mirror to starboard."""
    env = Environment(wind=Wind(20.0, 90.0 * DEG))
    calm, windy = evaluate(ship, {}, 0.0), evaluate(ship, {}, 0.0, environment=env)
    tau = windy.environment_forces
    assert tau is not None and tau[1] < 0.0 and tau[2] < 0.0
    values = ship.table.published
    expected = np.linalg.solve(mmg.mass_matrix(values), [tau[0], tau[1], tau[3]])
    got = [windy.derivative[k] - calm.derivative[k] for k in ("u", "v", "r")]
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-15)
    assert windy.derivative["p"] - calm.derivative["p"] == pytest.approx(tau[2] / values["I_xx"], rel=1e-9)
    port, starboard = (
        simulate.simulate(ship, Step(0.0), duration=120.0, environment=Environment(wind=Wind(20.0, a * DEG)))
        for a in (90.0, 270.0)
    )
    assert port.series["phi"][-1] < 0.0
    np.testing.assert_allclose(port.series["phi"], -starboard.series["phi"], rtol=0.0, atol=1e-12)


def test_turning_circles_beside_the_3_dof_model(definition: VesselDefinition) -> None:
    """The roll DOF changes the turn only through the kinematics (psi_dot = r cos(phi)): the heel of a few
    tenths of a degree leaves the 35 deg tactical diameter of the 3-DOF model within 0.1 %
    (docs/own-ship.md's table)."""
    four, three = (runs.Setup(v) for v in (Vessel.from_definition(definition), three_dof(definition)))
    t4: Any = registry.run("turning_circle", four, side="port").measured
    t3: Any = registry.run("turning_circle", three, side="port").measured
    assert t4.tactical_diameter == pytest.approx(t3.tactical_diameter, rel=1e-3)
    assert get_vessel("kvlcc2").family == "mmg"  # the built-in ships keep the 3-DOF family


def test_sensitivity_sees_the_roll_parameters_and_roll_leaves_steering_alone(ship: Vessel) -> None:
    """P&B's J_roll and J_steering (sensitivity.py) on the 4-DOF ship: K_p is a default parameter (a roll
    damping coefficient of the hull); halving the damping ratio and K_p itself (derived from it) are the
    same run; KG moves both heights and the heel; roll never reaches the sway-yaw energy (no Y_phi, N_phi)."""
    assert "K_p" in sensitivity.default_parameters(ship)
    study = sensitivity.plan(ship, ["K_p", "zeta_roll", "KG", "N_r"], [-50.0], ["step"], duration=200.0)
    rows = {r.parameter: r for r in sensitivity.run_study(study).rows}
    assert all(r.status == "ok" for r in rows.values())
    k, z = rows["K_p"], rows["zeta_roll"]
    assert k.roll_change is not None and k.roll_change > 0.0  # less damping, more roll
    assert k.roll_change == pytest.approx(z.roll_change, rel=1e-9)
    assert rows["KG"].roll_change is not None and rows["KG"].roll_change < -50.0  # lower CG: z_H, z_R smaller
    assert all(abs(rows[n].steering_change or 0.0) < 1e-9 for n in ("K_p", "zeta_roll", "KG"))
    assert abs(rows["N_r"].steering_change or 0.0) > 1.0


def test_identification_recovers_a_yaw_and_a_roll_parameter_from_heel_records(ship: Vessel) -> None:
    """The identification (issue 27) on the 4-DOF ship: records of a truth with N_r x 1.2 and the roll
    damping ratio x 1.6 (heading, yaw rate and heel, noise-free) give both factors back within 1 %."""
    truth = {"N_r": 1.2, "zeta_roll": 1.6}
    made = []
    for label, cmd in (("zig-zag 20/20", ZigZag(20.0 * DEG, 20.0 * DEG)), ("turn 35", Step(35.0 * DEG))):
        r = simulate.simulate(ship, cmd, duration=600.0, sample_time=0.5, scales=truth)
        s = r.series
        columns = {
            "time_s": r.time,
            "rudder_deg": s["delta"] / DEG,
            "heading_deg": s["psi"] / DEG,
            "yaw_rate_deg_s": s["r"] / DEG,
            "heel_deg": s["phi"] / DEG,
        }
        made.append(records.check_record(columns, label, label, None))
    result = identify.identify(identify.plan(ship, made, (), list(truth)))
    got = {e.name: e.scale for e in result.estimates}
    for name, factor in truth.items():
        assert got[name] == pytest.approx(factor, rel=1e-2), name
