"""What the linear lateral model says (P&B section 8.1, Fossen 7.2, 7.4): eigenvalues, the roll mode,
transfer functions (scipy.signal), Bode data, Fossen's decoupled roll (7.145) and sway-yaw (7.146)
subsystems, the Nomoto constants (7.46)-(7.49) and the steady pivot point (7.64)-(7.65).

:func:`analyse` linearises with :func:`backend.ships.linearize.linearize` and derives everything from the
:class:`~backend.ships.linearize.LinearModel`. A quantity the model has no state for (roll of a 3-DOF
ship, sway of a Nomoto model) is None, never zero.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, TypeVar

import numpy as np
import scipy.linalg
from scipy import signal

from backend.ships.errors import ModelError
from backend.ships.linearize import LinearModel, linearize
from backend.ships.params import Values
from backend.ships.vessels.base import LATERAL, Vessel

T = TypeVar("T")
OUTPUTS = {"roll": "phi", "yaw_rate": "r", "heading": "psi", "sway": "v"}
FORCE_STATES = ("v", "p", "r")  # the lateral states with a force equation (rows Y, K, N)


def _mass_matrix_vpr(vessel: Vessel, values: Values) -> np.ndarray:
    """The dimensional mass matrix over the vessel's force states (v, p, r for a 4-DOF ship)."""
    if vessel.lateral_mass is None:
        raise ValueError(f"{vessel.id} publishes no mass matrix")
    return vessel.lateral_mass(values)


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
    """r/delta = K (1 + T3 s) / ((1 + T1 s)(1 + T2 s)) (7.46), T = T1 + T2 - T3 (7.48). K in 1/s.
    ``order`` 1: r/delta = K / (1 + T s) (7.49), with T1 = T and T2 = T3 = 0."""

    K: float
    T1: float
    T2: float
    T3: float
    order: Literal[1, 2] = 2

    @property
    def T(self) -> float:
        return self.T1 + self.T2 - self.T3


@dataclass(frozen=True)
class Analysis:
    model: LinearModel
    eigenvalues: np.ndarray  # of the model without the heading integrator
    roll_mode: Mode | None
    roll_period_formula: float | None
    transfer_functions: dict[str, TransferFunction]  # only the outputs the model has a state for
    roll_subsystem: tuple[np.ndarray, np.ndarray] | None  # (7.145): A (2x2) in [p, phi], B (2,)
    sway_yaw_subsystem: tuple[np.ndarray, np.ndarray]  # (7.146): A, B in ``sway_yaw_states``
    roll_subsystem_mode: Mode | None
    nomoto: Nomoto | None
    pivot_point: float | None  # m, > 0 forward of the origin: Fossen (7.65) with the force-level derivatives
    pivot_point_decoupled: float | None  # m, -K_v / K (7.64) of the decoupled sway-yaw subsystem (7.146)
    pivot_point_coupled: float | None  # m, -v / r in the steady turn of the full linear model
    omega: np.ndarray
    frequency_response: dict[str, tuple[np.ndarray, np.ndarray]]  # output -> (magnitude dB, phase deg)
    sway_yaw_states: tuple[str, ...] = ("v", "r", "psi")

    @property
    def states(self) -> tuple[str, ...]:
        return self.model.states


def _mode(lam: complex) -> Mode:
    wn = abs(lam)
    return Mode(eigenvalue=lam, natural_frequency=wn, damping_ratio=-lam.real / wn, period=2 * math.pi / wn)


def _dynamic(states: tuple[str, ...]) -> list[int]:
    """Indices of the states other than the heading: psi neither feeds back nor is needed for r, v, phi,
    so its integrator (a pole at 0) is left out of eigenvalues and transfer functions."""
    return [i for i, n in enumerate(states) if n != "psi"]


def roll_mode(A: np.ndarray, states: tuple[str, ...] = LATERAL) -> Mode | None:
    """The oscillatory mode (Im > 0) with the largest roll-angle participation, or None if none (or no
    roll state)."""
    if "phi" not in states:
        return None
    dyn = _dynamic(states)
    lat = A[np.ix_(dyn, dyn)]
    i_phi = [states[i] for i in dyn].index("phi")
    eig, right = np.linalg.eig(lat)
    try:
        left = np.linalg.inv(right)
    except np.linalg.LinAlgError:  # a defective matrix (a repeated eigenvalue): no eigenvector basis
        left = np.linalg.pinv(right)
    best = None
    best_part = -1.0
    for i, lam in enumerate(eig):
        if lam.imag <= 1e-9:
            continue
        participation = abs(right[i_phi, i] * left[i, i_phi])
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


def has_output(states: tuple[str, ...], output: str) -> bool:
    """Whether the model has the state of ``output`` (heading also needs the yaw rate)."""
    name = OUTPUTS[output]
    return name in states and (name != "psi" or "r" in states)


def transfer_function(
    A: np.ndarray, B: np.ndarray, output: str, states: tuple[str, ...] = LATERAL
) -> TransferFunction:
    """delta -> output. phi, r and v from the system without psi (psi neither feeds back nor is observed
    there, so its pole at 0 would only cancel); heading = (r/delta) / s."""
    name = OUTPUTS[output]
    dyn = _dynamic(states)
    names = [states[i] for i in dyn]
    C = np.zeros(len(dyn))
    C[names.index("r" if name == "psi" else name)] = 1.0
    zeros, poles, gain = _zpk(A[np.ix_(dyn, dyn)], B[dyn], C)
    if name == "psi":
        poles = np.sort_complex(np.append(poles, 0.0))
    num = gain * np.real_if_close(np.poly(zeros)) if zeros.size else np.array([gain])
    den = np.real_if_close(np.poly(poles))
    return TransferFunction(
        num=np.real(num).astype(float), den=np.real(den).astype(float), zeros=zeros, poles=poles, gain=gain
    )


def nomoto_constants(A_vr: np.ndarray, B_vr: np.ndarray, r_index: int = 1) -> Nomoto:
    """K, T1, T2, T3 of r/delta for a two-state yaw subsystem (the sway-yaw [v, r] of (7.146), or a
    second-order Nomoto model's own [r, q]); first-order constants for a one-state [r] subsystem."""
    if A_vr.shape == (1, 1):
        a, b = float(A_vr[0, 0]), float(B_vr[0])
        return _finite_nomoto(Nomoto(K=-b / a, T1=-1.0 / a, T2=0.0, T3=0.0, order=1))
    C = np.zeros((1, 2))
    C[0, r_index] = 1.0
    num, den = signal.ss2tf(A_vr, B_vr.reshape(2, 1), C, np.zeros((1, 1)))
    b1, b0 = num[0][-2], num[0][-1]
    a1, a0 = den[-2], den[-1]
    poles = np.roots([1.0, a1, a0])
    if np.any(np.abs(poles.imag) > 1e-12 * np.max(np.abs(poles))):
        raise ValueError("the sway-yaw poles are complex: no real Nomoto time constants")
    # T1 >= T2 by value (as for the P&B ships since the start); Table 7.1 lists the tanker's negative,
    # dominant time constant first, so its T1, T2 come out swapped: the same model (docs/model.md)
    t1, t2 = sorted((-1.0 / p.real for p in poles), reverse=True)
    return _finite_nomoto(Nomoto(K=float(b0 / a0), T1=float(t1), T2=float(t2), T3=float(b1 / b0)))


def _finite_nomoto(n: Nomoto) -> Nomoto:
    """``n``; ValueError where a constant (or T) is not finite: a singular or overflowing yaw subsystem
    (a pole at 0 makes T infinite) has no Nomoto model, rather than one of infinities."""
    if not all(math.isfinite(x) for x in (n.K, n.T1, n.T2, n.T3, n.T)):
        raise ValueError("the Nomoto constants are not finite")
    return n


def roll_period_formula(vessel: Vessel, values: Values) -> float:
    """T0 = 2 pi sqrt((I_xx - K_pdot) / (rho g nabla GM)), P&B section 8.1 (with I_xx, not I_zz)."""
    H = _mass_matrix_vpr(vessel, values)  # H[1, 1] = I_xx - K_pdot, dimensional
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
    rows, which is why :attr:`Analysis.pivot_point_decoupled` differs. A 3-DOF model needs no H: its rows
    are the sway and yaw equations themselves."""
    states = model.states
    if "v" not in states or "r" not in states:
        raise ValueError("no sway and yaw states: no pivot point")
    rows = [states.index(n) for n in FORCE_STATES if n in states]
    F, G = model.A[rows], model.B[rows]
    if "p" in states:
        H = _mass_matrix_vpr(vessel, values)
        F, G = H @ F, H @ G
    force_names = [n for n in FORCE_STATES if n in states]
    iy, i_n = force_names.index("v"), force_names.index("r")
    jv, jr = states.index("v"), states.index("r")
    y_v, y_r, n_v, n_r, y_d, n_d = F[iy, jv], F[iy, jr], F[i_n, jv], F[i_n, jr], G[iy], G[i_n]
    return float(-(n_r * y_d - y_r * n_d) / (y_v * n_d - n_v * y_d))


def default_omega(n: int = 200) -> np.ndarray:
    """10^-3 .. 10^1 rad/s: below the slowest sway-yaw pole, beyond the roll resonance (~0.2-0.9 rad/s)."""
    return np.logspace(-3, 1, n)


def frequency_response(
    A: np.ndarray, B: np.ndarray, omega: np.ndarray, states: tuple[str, ...] = LATERAL
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(magnitude dB, unwrapped phase deg) of C (j w I - A)^-1 B for each output the model has (psi from
    the full model, which has the integrator)."""
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    eye = np.eye(len(states))
    resp = np.array([np.linalg.solve(1j * w * eye - A, B) for w in omega])  # (n_omega, n)
    for output, name in OUTPUTS.items():
        if not has_output(states, output):
            continue
        h = resp[:, states.index(name)]
        out[output] = (20 * np.log10(np.abs(h)), np.degrees(np.unwrap(np.angle(h))))
    return out


def _defined(fn: Callable[[], T]) -> T | None:
    """``fn()``, or None where the quantity is undefined for these parameters (a singular steady state,
    complex sway-yaw poles, GM <= 0 in T0, no state for it) or not finite."""
    try:
        value = fn()
    except (ValueError, ZeroDivisionError, FloatingPointError, np.linalg.LinAlgError, KeyError):
        return None
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def analyse(
    vessel: Vessel, values: Values, speed: float, method: str = "numeric", n_omega: int = 200
) -> Analysis:
    """Everything derived from the linear model; quantities undefined for odd parameters, or for which
    the model has no state, are None."""
    model = linearize(vessel, values, speed, method)
    A, B = model.A, model.B
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise ModelError("the linearised model is not finite for these parameters", "parameters")
    try:
        return _analyse(vessel, values, model, n_omega)
    except (np.linalg.LinAlgError, ZeroDivisionError, FloatingPointError) as err:
        # parameters each admissible whose linear model is numerically singular (a mass 1e300 times another)
        raise ModelError(f"the linear model of these parameters is singular ({err})", "parameters") from None


def _analyse(vessel: Vessel, values: Values, model: LinearModel, n_omega: int) -> Analysis:
    A, B, states = model.A, model.B, model.states
    dyn = _dynamic(states)
    roll_idx = [states.index(n) for n in ("p", "phi") if n in states]
    roll = (A[np.ix_(roll_idx, roll_idx)], B[roll_idx]) if len(roll_idx) == 2 else None
    sy_idx = [i for i, n in enumerate(states) if n not in ("p", "phi")]
    sy_states = tuple(states[i] for i in sy_idx)
    sy = (A[np.ix_(sy_idx, sy_idx)], B[sy_idx])
    yaw_idx = [i for i in sy_idx if states[i] != "psi"]  # [v, r], [r, q] or [r]
    A_vr, B_vr = A[np.ix_(yaw_idx, yaw_idx)], B[yaw_idx]
    yaw_names = [states[i] for i in yaw_idx]

    def nomoto() -> Nomoto:
        if "r" not in yaw_names or len(yaw_names) > 2:
            raise ValueError("no one- or two-state yaw subsystem")
        return nomoto_constants(A_vr, B_vr, yaw_names.index("r"))

    def steady_pivot(idx: list[int]) -> float:
        names = [states[i] for i in idx]
        steady = -np.linalg.solve(A[np.ix_(idx, idx)], B[idx])  # per unit delta in the steady turn, (7.63)
        return float(-steady[names.index("v")] / steady[names.index("r")])

    roll_osc = [] if roll is None else [complex(e) for e in np.linalg.eigvals(roll[0]) if e.imag > 1e-9]
    omega = default_omega(n_omega)
    has_roll = "phi" in states
    return Analysis(
        model=model,
        eigenvalues=np.linalg.eigvals(A[np.ix_(dyn, dyn)]),
        roll_mode=roll_mode(A, states),
        roll_period_formula=_defined(lambda: roll_period_formula(vessel, values)) if has_roll else None,
        transfer_functions={k: transfer_function(A, B, k, states) for k in OUTPUTS if has_output(states, k)},
        roll_subsystem=roll,
        sway_yaw_subsystem=sy,
        sway_yaw_states=sy_states,
        roll_subsystem_mode=_mode(roll_osc[0]) if roll_osc else None,
        nomoto=_defined(nomoto),
        pivot_point=_defined(lambda: pivot_point_765(vessel, values, model)),
        pivot_point_decoupled=_defined(lambda: steady_pivot(yaw_idx)),
        pivot_point_coupled=_defined(lambda: steady_pivot(dyn)),
        omega=omega,
        frequency_response=frequency_response(A, B, omega, states),
    )
