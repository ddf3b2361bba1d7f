"""Linearised sway-roll-yaw models about straight running (P&B section 7.2, Fossen 7.4).

State ``z = [v, p, r, phi, psi]`` (SI, rad), input the actual rudder angle delta (rad):
``z_dot = A z + B delta``. Two independent computations:

- :func:`numeric`: a central-difference Jacobian of the full nonlinear right-hand side (rudder tilt, stall
  and every Table 6/8 term included) at straight running with the thrust that holds the approach speed;
- :func:`analytic`: the report's matrices, H^-1 times the force Jacobian of eqs. (50)-(56) with the
  misprints of docs/model.md corrected (container: eq. (51) with the RPMM rudder (41); naval vessel:
  eqs. (54)-(56), untilted rudders and small angles as the report assumes).

:func:`analyse` adds eigenvalues, the roll mode, transfer functions (scipy.signal), Bode data, Fossen's
decoupled roll (7.145) and sway-yaw (7.146) subsystems, the second-order Nomoto constants (7.46)-(7.48) and
the steady pivot point (7.64)-(7.65).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
import scipy.linalg
from numba import njit
from scipy import signal

from backend.ships import dynamics, integrate
from backend.ships.params import Values
from backend.ships.vessels.base import Vessel

T = TypeVar("T")
LATERAL = ("v", "p", "r", "phi", "psi")
OUTPUTS = {"roll": "phi", "yaw_rate": "r", "heading": "psi", "sway": "v"}
METHODS = ("numeric", "analytic")


@dataclass(frozen=True)
class LinearModel:
    """``A`` (5, 5) and ``B`` (5,) in z = [v, p, r, phi, psi], SI and rad, about straight running at
    ``speed`` (m/s)."""

    A: np.ndarray
    B: np.ndarray
    speed: float
    method: str


def _rhs_at(vessel: Vessel, values: Values, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    built = vessel.build(values, speed)
    return built.P, built.S, built.x0


def numeric(vessel: Vessel, values: Values, speed: float) -> LinearModel:
    """Jacobian of the nonlinear model with respect to (v, p, r, phi, psi, delta) by central differences
    with one Richardson step, D = 2 D(h/2) - D(h).

    The modulus terms (Y_v|v| v|v|, K_p|p| p|p|, ...) have zero slope at zero, but a plain central
    difference gives them a slope of coefficient x h; the Richardson step removes that O(h) error exactly
    and leaves O(h^2). h is 1e-5 of each variable's natural scale (speed for v, speed / L for the rates,
    1 rad for the angles and the rudder).
    """
    P, S, x0 = _rhs_at(vessel, values, speed)
    idx = [vessel.channels[n] for n in LATERAL]
    length = values["L_pp"]
    scales = {"v": speed, "p": speed / length, "r": speed / length, "phi": 1.0, "psi": 1.0}
    work = np.zeros(integrate.WORK_SIZE)

    def f(x: np.ndarray, delta: float) -> np.ndarray:
        dx = np.zeros(x.size)
        vessel.rhs(x, delta, P, S, dx, work)
        return dx[idx]

    def central(j: int | None, h: float) -> np.ndarray:
        if j is None:
            return np.asarray((f(x0, h) - f(x0, -h)) / (2 * h))
        e = np.zeros(x0.size)
        e[idx[j]] = h
        return np.asarray((f(x0 + e, 0.0) - f(x0 - e, 0.0)) / (2 * h))

    def derivative(j: int | None, scale: float) -> np.ndarray:
        h = 1e-5 * scale
        return np.asarray(2 * central(j, h / 2) - central(j, h))

    A = np.column_stack([derivative(j, scales[name]) for j, name in enumerate(LATERAL)])
    B = derivative(None, 1.0)
    return LinearModel(A=A, B=B, speed=speed, method="numeric")


def _mass_matrix_vpr(vessel: Vessel, values: Values) -> np.ndarray:
    """The (v, p, r) block of H (eq. (45)), dimensional."""
    P, _, _ = _rhs_at(vessel, values, values["U_nom"])
    hinv = P[dynamics.HINV : dynamics.HINV + 16].reshape(4, 4)
    return np.linalg.inv(hinv)[1:, 1:]


def _assemble(H: np.ndarray, F: np.ndarray, G: np.ndarray, speed: float, method: str) -> LinearModel:
    """A, B from the force Jacobians F (3 x 5: Y, K, N rows) and G (3,), eq. (50): H^-1 [F; G]."""
    A = np.zeros((5, 5))
    B = np.zeros(5)
    Hinv = np.linalg.inv(H)
    A[:3, :] = Hinv @ F
    B[:3] = Hinv @ G
    A[3, 1] = 1.0  # phi_dot = p
    A[4, 2] = 1.0  # psi_dot = r cos(phi) ~ r
    return LinearModel(A=A, B=B, speed=speed, method=method)


def _analytic_container(vessel: Vessel, v: Values, speed: float) -> LinearModel:
    """Eq. (51) in SI. Rows Y, K, N; columns v, p, r, phi, psi. N row, r column: N'_r - m' x'_G u'
    (the printed z'_G is a misprint, model-notes.md). At a speed other than U_nom the u'_a terms of
    Table 6 that are linear in a state enter too (Y_pu u'_a, Y_du u'_a, ...), as eq. (51) shows for p."""
    L, rho, U = v["L_pp"], v["rho"], speed
    ua = (U - v["U_nom"]) / U  # u'_a at straight running
    qF = 0.5 * rho * U * U * L * L  # force per unit prime force
    qM = qF * L
    m, xg, zg = v["m"], v["x_G"], v["z_G"]
    F = np.zeros((3, 5))
    G = np.zeros(3)
    for row, (force, q) in enumerate((("Y", qF), ("K", qM), ("N", qM))):

        def c(name: str, force: str = force) -> float:
            return float(v.get(f"{force}_{name}", 0.0))  # an absent coefficient (K_phi) is 0

        # d(prime var)/d(state): v' = v / U, p' = p L / U, r' = r L / U, phi
        F[row, 0] = c("v") * q / U
        F[row, 1] = (c("p") + c("pu") * ua) * q * L / U
        F[row, 2] = c("r") * q * L / U
        F[row, 3] = c("phi") * q
        G[row] = (c("d") + c("du") * ua) * q
    F[1, 3] -= rho * v["g"] * v["displacement"] * v["GM"]  # -(rho g nabla GM), dGz/dphi = GM at 0
    # rigid-body terms of eq. (44): -m u r (Y), + m z_G u r (K), - m x_G u r (N), u = U
    F[0, 2] -= m * U
    F[1, 2] += m * zg * U
    F[2, 2] -= m * xg * U
    return _assemble(_mass_matrix_vpr(vessel, v), F, G, speed, "analytic")


def _analytic_naval(vessel: Vessel, v: Values, speed: float) -> LinearModel:
    """Eqs. (54)-(56) in SI, with (55)'s Y row, r column as -(x_cp - x_G) (the printed sign is wrong)
    and every Table 8 term linear in a state (the table's zero ones included, so overrides act)."""
    u = speed
    m, xg, zg = v["m"], v["x_G"], v["z_G"]
    F = np.array(
        [
            [
                v["Y_|u|v"] * abs(u),
                v["Y_p"] + v["Y_|u|p"] * abs(u),
                (v["Y_ur"] - m) * u,
                v["Y_phiuu"] * u * u + v["Y_phi"],
                0.0,
            ],
            [
                v["K_|u|v"] * abs(u),
                v["K_p"] + v["K_|u|p"] * abs(u),
                (v["K_ur"] + m * zg) * u,
                v["K_phiuu"] * u * u - v["rho"] * v["g"] * v["displacement"] * v["GM"],
                0.0,
            ],
            [
                v["N_|u|v"] * abs(u),
                v["N_p"] + v["N_|u|p"] * abs(u),
                v["N_|u|r"] * abs(u) - m * xg * u,
                v["N_phiu|u|"] * u * abs(u) + v["N_phi"],
                0.0,
            ],
        ]
    )
    # eq. (55)-(56): Y_duu V_av^2 with Y_duu of Table 8 (which includes (V_av/U)^2, see the vessel module)
    dx = v["l_x"] - xg  # x_cp - x_G
    dz = v["l_z"] - zg  # z_cp - z_G
    c = v["Y_duu"] * u * u / u
    F[:, 0] += c * np.array([-1.0, dz, -dx])
    F[:, 2] += c * np.array([-dx, dz * dx, -dx * dx])
    G = v["Y_duu"] * u * u * np.array([1.0, -dz, dx])
    return _assemble(_mass_matrix_vpr(vessel, v), F, G, speed, "analytic")


_ANALYTIC = {"container_rpmm": _analytic_container, "naval_vessel": _analytic_naval}


def analytic(vessel: Vessel, values: Values, speed: float) -> LinearModel:
    """The report's closed-form linear model; ``ValueError`` for a vessel without one."""
    if vessel.id not in _ANALYTIC:
        raise ValueError(f"no analytic linearisation for {vessel.id}; use method 'numeric'")
    return _ANALYTIC[vessel.id](vessel, values, speed)


def linearize(vessel: Vessel, values: Values, speed: float, method: str = "numeric") -> LinearModel:
    if method == "numeric":
        return numeric(vessel, values, speed)
    if method == "analytic":
        return analytic(vessel, values, speed)
    raise ValueError(f"method must be one of {METHODS}, got {method!r}")


# --- analysis ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TransferFunction:
    """delta (rad) -> output (SI/rad): num/den in descending powers of s; k prod(s - z) / prod(s - p)."""

    num: np.ndarray
    den: np.ndarray
    zeros: np.ndarray
    poles: np.ndarray
    gain: float

    @property
    def non_minimum_phase(self) -> bool:
        return bool(np.any(self.zeros.real > 1e-9))

    def __call__(self, s: complex | np.ndarray) -> np.ndarray:
        return np.polyval(self.num, s) / np.polyval(self.den, s)


@dataclass(frozen=True)
class Mode:
    eigenvalue: complex
    natural_frequency: float  # rad/s, |lambda|
    damping_ratio: float
    period: float  # 2 pi / |lambda| (s)


@dataclass(frozen=True)
class Nomoto:
    """r/delta = K (1 + T3 s) / ((1 + T1 s)(1 + T2 s)) (7.46), T = T1 + T2 - T3 (7.48). K in 1/s."""

    K: float
    T1: float
    T2: float
    T3: float

    @property
    def T(self) -> float:
        return self.T1 + self.T2 - self.T3


@dataclass(frozen=True)
class Analysis:
    model: LinearModel
    eigenvalues: np.ndarray
    roll_mode: Mode | None
    roll_period_formula: float | None
    transfer_functions: dict[str, TransferFunction]
    roll_subsystem: tuple[np.ndarray, np.ndarray]  # (7.145): A (2x2) in [p, phi], B (2,)
    sway_yaw_subsystem: tuple[np.ndarray, np.ndarray]  # (7.146): A (3x3) in [v, r, psi], B (3,)
    roll_subsystem_mode: Mode | None
    nomoto: Nomoto | None
    pivot_point: float | None  # m, > 0 forward of the origin: Fossen (7.65) with the force-level derivatives
    pivot_point_decoupled: float | None  # m, -K_v / K (7.64) of the decoupled sway-yaw subsystem (7.146)
    pivot_point_coupled: float | None  # m, -v / r in the steady turn of the full sway-roll-yaw linear model
    omega: np.ndarray
    frequency_response: dict[str, tuple[np.ndarray, np.ndarray]]  # output -> (magnitude dB, phase deg)


def _mode(lam: complex) -> Mode:
    wn = abs(lam)
    return Mode(eigenvalue=lam, natural_frequency=wn, damping_ratio=-lam.real / wn, period=2 * math.pi / wn)


def roll_mode(A: np.ndarray) -> Mode | None:
    """The oscillatory mode (Im > 0) with the largest roll-angle participation, or None if none."""
    lat = A[:4, :4]
    eig, right = np.linalg.eig(lat)
    left = np.linalg.inv(right)
    best = None
    best_part = -1.0
    for i, lam in enumerate(eig):
        if lam.imag <= 1e-9:
            continue
        participation = abs(right[3, i] * left[i, 3])
        if participation > best_part:
            best, best_part = complex(lam), participation
    return None if best is None else _mode(best)


def _zpk(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Invariant zeros (finite generalised eigenvalues of the Rosenbrock pencil), poles and gain of the
    SISO system (A, B, C, 0). More robust than differencing characteristic polynomials (ss2tf), whose
    round-off leaves spurious huge zeros when C B = 0."""
    n = A.shape[0]
    pencil_a = np.block([[A, B.reshape(n, 1)], [C.reshape(1, n), np.zeros((1, 1))]])
    pencil_b = np.block([[np.eye(n), np.zeros((n, 1))], [np.zeros((1, n)), np.zeros((1, 1))]])
    gen = scipy.linalg.eigvals(pencil_a, pencil_b)
    zeros = np.sort_complex(gen[np.isfinite(gen) & (np.abs(gen) < 1e8)])
    poles = np.sort_complex(np.linalg.eigvals(A).astype(complex))
    rel_degree = n - zeros.size
    gain = float(C @ np.linalg.matrix_power(A, rel_degree - 1) @ B)  # first Markov parameter
    return zeros, poles, gain


def transfer_function(A: np.ndarray, B: np.ndarray, output: str) -> TransferFunction:
    """delta -> output. phi, r and v from the 4-state [v, p, r, phi] system (psi neither feeds back nor
    is observed there, so its pole at 0 would only cancel); heading = (r/delta) / s."""
    name = OUTPUTS[output]
    C = np.zeros(4)
    C[LATERAL.index("r" if name == "psi" else name)] = 1.0
    zeros, poles, gain = _zpk(A[:4, :4], B[:4], C)
    if name == "psi":
        poles = np.sort_complex(np.append(poles, 0.0))
    num = gain * np.real_if_close(np.poly(zeros)) if zeros.size else np.array([gain])
    den = np.real_if_close(np.poly(poles))
    return TransferFunction(
        num=np.real(num).astype(float), den=np.real(den).astype(float), zeros=zeros, poles=poles, gain=gain
    )


def nomoto_constants(A_vr: np.ndarray, B_vr: np.ndarray) -> Nomoto:
    """K, T1, T2, T3 of r/delta for the sway-yaw subsystem [v, r] (7.146)."""
    num, den = signal.ss2tf(A_vr, B_vr.reshape(2, 1), np.array([[0.0, 1.0]]), np.zeros((1, 1)))
    b1, b0 = num[0][-2], num[0][-1]
    a1, a0 = den[-2], den[-1]
    poles = np.roots([1.0, a1, a0])
    if np.any(np.abs(poles.imag) > 1e-12 * np.max(np.abs(poles))):
        raise ValueError("the sway-yaw poles are complex: no real Nomoto time constants")
    t1, t2 = sorted((-1.0 / p.real for p in poles), reverse=True)
    return Nomoto(K=float(b0 / a0), T1=float(t1), T2=float(t2), T3=float(b1 / b0))


def roll_period_formula(vessel: Vessel, values: Values) -> float:
    """T0 = 2 pi sqrt((I_xx - K_pdot) / (rho g nabla GM)), P&B section 8.1 (with I_xx, not I_zz)."""
    H = _mass_matrix_vpr(vessel, values)  # H[1, 1] = I_xx - K_pdot, dimensional for either vessel
    return (
        2
        * math.pi
        * math.sqrt(H[1, 1] / (values["rho"] * values["g"] * values["displacement"] * values["GM"]))
    )


def pivot_point_765(vessel: Vessel, values: Values, model: LinearModel) -> float:
    """x_p = -(N_r Y_d - (Y_r - m u0) N_d) / (Y_v N_d - N_v Y_d), Fossen (7.65), with the force-level
    derivatives H A and H B (``Y_r`` there includes the -m u0 of the rigid body). The steady state of the
    force equations does not depend on the mass matrix, so this is the pivot point of the steady turn of
    the sway-yaw equations with roll frozen; H^-1 of a 4-DOF ship mixes roll into the decoupled (7.146)
    rows, which is why :attr:`Analysis.pivot_point_decoupled` differs."""
    H = _mass_matrix_vpr(vessel, values)
    F, G = H @ model.A[:3], H @ model.B[:3]
    y_v, y_r, n_v, n_r, y_d, n_d = F[0, 0], F[0, 2], F[2, 0], F[2, 2], G[0], G[2]
    return float(-(n_r * y_d - y_r * n_d) / (y_v * n_d - n_v * y_d))


def default_omega(n: int = 200) -> np.ndarray:
    """10^-3 .. 10^1 rad/s: below the slowest sway-yaw pole, beyond the roll resonance (~0.2-0.9 rad/s)."""
    return np.logspace(-3, 1, n)


def frequency_response(
    A: np.ndarray, B: np.ndarray, omega: np.ndarray
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(magnitude dB, unwrapped phase deg) of C (j w I - A)^-1 B for each output (psi from the full 5-state
    model, which has the integrator)."""
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    eye = np.eye(5)
    resp = np.array([np.linalg.solve(1j * w * eye - A, B) for w in omega])  # (n, 5)
    for output, name in OUTPUTS.items():
        h = resp[:, LATERAL.index(name)]
        out[output] = (20 * np.log10(np.abs(h)), np.degrees(np.unwrap(np.angle(h))))
    return out


def _defined(fn: Callable[[], T]) -> T | None:
    """``fn()``, or None where the quantity is undefined for these parameters (a singular steady state,
    complex sway-yaw poles, GM <= 0 in T0) or not finite."""
    try:
        value = fn()
    except (ValueError, ZeroDivisionError, FloatingPointError, np.linalg.LinAlgError):
        return None
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def analyse(
    vessel: Vessel, values: Values, speed: float, method: str = "numeric", n_omega: int = 200
) -> Analysis:
    """Everything derived from the linear model; quantities undefined for odd parameters are None."""
    model = linearize(vessel, values, speed, method)
    A, B = model.A, model.B
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise ValueError("the linearised model is not finite for these parameters")
    iv, ip, ir, iphi, ipsi = range(5)
    roll_A = A[np.ix_([ip, iphi], [ip, iphi])]
    roll_B = B[[ip, iphi]]
    sy_A = A[np.ix_([iv, ir, ipsi], [iv, ir, ipsi])]
    sy_B = B[[iv, ir, ipsi]]
    A_vr = A[np.ix_([iv, ir], [iv, ir])]
    B_vr = B[[iv, ir]]

    def decoupled_pivot() -> float:
        steady = -np.linalg.solve(A_vr, B_vr)  # (v, r) per unit delta in the steady turn, (7.63)
        return float(-steady[0] / steady[1])

    def coupled_pivot() -> float:
        steady = -np.linalg.solve(A[:4, :4], B[:4])  # (v, p, r, phi) per unit delta
        return float(-steady[0] / steady[2])

    roll_osc = [complex(e) for e in np.linalg.eigvals(roll_A) if e.imag > 1e-9]
    omega = default_omega(n_omega)
    return Analysis(
        model=model,
        eigenvalues=np.linalg.eigvals(A[:4, :4]),
        roll_mode=roll_mode(A),
        roll_period_formula=_defined(lambda: roll_period_formula(vessel, values)),
        transfer_functions={k: transfer_function(A, B, k) for k in OUTPUTS},
        roll_subsystem=(roll_A, roll_B),
        sway_yaw_subsystem=(sy_A, sy_B),
        roll_subsystem_mode=_mode(roll_osc[0]) if roll_osc else None,
        nomoto=_defined(lambda: nomoto_constants(A_vr, B_vr)),
        pivot_point=_defined(lambda: pivot_point_765(vessel, values, model)),
        pivot_point_decoupled=_defined(decoupled_pivot),
        pivot_point_coupled=_defined(coupled_pivot),
        omega=omega,
        frequency_response=frequency_response(A, B, omega),
    )


# --- the linear model as a vessel family for the integrator --------------------------------------------

LIN_SPEED = 3
LIN_A = 4  # 25 entries, row-major
LIN_B = LIN_A + 25  # 5 entries
LIN_SIZE = LIN_B + 5


def pack_linear(model: LinearModel, steering: tuple[float, float, float]) -> np.ndarray:
    """``P`` for :func:`linear_rhs`: steering, approach speed, A and B."""
    P = np.zeros(LIN_SIZE)
    P[0:3] = steering
    P[LIN_SPEED] = model.speed
    P[LIN_A : LIN_A + 25] = model.A.ravel()
    P[LIN_B : LIN_B + 5] = model.B
    return P


@njit(cache=True, nogil=True)
def linear_rhs(
    x: np.ndarray, delta: float, P: np.ndarray, S: np.ndarray, dx: np.ndarray, work: np.ndarray
) -> None:
    """The linear model in the state layout of ``dynamics`` (u, v, p, r, phi, psi, north, east): surge held
    at the approach speed, z = [v, p, r, phi, psi] from A z + B delta, the track from the kinematics."""
    for i in range(5):
        acc = P[LIN_B + i] * delta
        for j in range(5):
            acc += P[LIN_A + 5 * i + j] * x[1 + j]
        dx[1 + i] = acc
    dx[0] = 0.0
    u, v, phi, psi = x[0], x[1], x[4], x[5]
    cphi = math.cos(phi)
    dx[6] = u * math.cos(psi) - v * math.sin(psi) * cphi
    dx[7] = u * math.sin(psi) + v * math.cos(psi) * cphi
