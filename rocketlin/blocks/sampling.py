"""Sampled control: zero-order hold and computation delay for continuous analysis; discretisation.

**Hold for continuous analysis.** A sampler followed by a zero-order hold of period T, seen from
the continuous loop at frequencies below the Nyquist frequency π/T, acts like

    H(s) = (1 − e^(−sT))/(sT),   H(jω) = e^(−jωT/2) · sinc(ωT/2),   sinc x = sin(x)/x

(the hold's impulse response is a unit pulse of length T, divided by T for the sampler's 1/T
gain; Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, 3rd ed., 1998, §6.2).
With a computation delay τ_c the element is ``e^(−sτ_c)·H(s)``. :class:`ZeroOrderHold` applies it
exactly; its Padé option replaces e^(−sT) in H by the [n/n] Padé approximant
R_n = P_n(−p)/P_n(p), p = sT: ``(1 − R_n)/p = 2·odd(P_n)(p)/(p·P_n(p))``, whose numerator
``2 Σ_{k odd} c_k p^(k−1)`` is a polynomial (the s = 0 zero of 1 − R_n cancels the 1/s exactly);
for n = 1 this is the familiar lag 1/(1 + sT/2).

**Exact discretisation.** :func:`discretize` with ``method='zoh'`` gives the exact sampled system
of a continuous one driven through a zero-order hold: ``[A_d B_d; 0 I] = expm([A B; 0 0]·T)``,
C and D unchanged, states keep their meaning (x_d[k] = x(kT)).

**Tustin with prewarping.** ``method='tustin'`` substitutes s = c(z − 1)/(z + 1) with
c = 2/T, or c = ω₀/tan(ω₀T/2) when prewarping at ω₀ so that the discrete response at e^(jω₀T)
equals the continuous one at jω₀ exactly. In state space, with M = (cI − A)⁻¹:
A_d = M(cI + A), B_d = √(2c)·M B, C_d = √(2c)·C M, D_d = D + C M B (the states are those of the
bilinear map, scaled; their names are kept). :func:`bilinear_prototype` inverts it: the
continuous system whose plain Tustin map at T is a given discrete filter (z = (c + s)/(c − s),
A = c(A_d − I)(A_d + I)⁻¹, B = √(2c)(A_d + I)⁻¹B_d, C = √(2c)C_d(A_d + I)⁻¹,
D = D_d − C_d(A_d + I)⁻¹B_d; it exists when the filter has no pole at z = −1). Prewarping a
filter at ω₀ is the same as the plain map of the prototype H(r·s), r = (ω₀T/2)/tan(ω₀T/2)
(:func:`prewarp_scale`), because c_prewarp = c/r: the textbook "prewarp the critical frequency,
then map" (Franklin, Powell & Workman §6.3.2).

**Exact sampling with a computation delay** (:func:`discretize_delayed`). The flight computer
samples y(kT), and the command computed from it leaves the hold at kT + τ_c and is held for one
period. Write τ_c = mT + αT with an integer m ≥ 0 and 0 ≤ α < 1. Over [kT, (k + 1)T) the plant
sees the command c[k − m − 1] until kT + αT and c[k − m] after it, so with v[k] = c[k − m]

    x[k+1] = Φ x[k] + Γ₁ v[k−1] + Γ₀ v[k],   Φ = e^{AT},
    Γ₀ = ∫₀^{(1−α)T} e^{Aσ}dσ B,   Γ₁ = e^{A(1−α)T} ∫₀^{αT} e^{Aσ}dσ B,

exact for a piecewise-constant input (Åström & Wittenmark, *Computer-Controlled Systems*,
3rd ed., 1997, §2.3 "computational delay"; its transfer function is the modified z-transform
(1 − z⁻¹)·Z_m{G(s)/s} with m' = 1 − α, Franklin, Powell & Workman §4.3.4). The state is
augmented with the previous command v[k−1] (one state per input, named
``{name}.hold.{input}``), and the whole frames m are left as the factor z^{−m}. The sample
y(kT) is taken before the new command leaves (causal read–compute–write): with α > 0 the
feedthrough D acts on v[k−1], with α = 0 on v[k] as in the plain hold.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg

from .._frozen import value_object
from ..errors import ModelError
from ..linsys import LinearSystem
from ._realize import check_nonnegative, check_positive, series, siso_system, zpk_abcd
from .delays import FrequencyElement, _check_order, pade, pade_coefficients

__all__ = [
    "ZeroOrderHold",
    "discretize",
    "discretize_delayed",
    "bilinear_prototype",
    "prewarp_scale",
]


@value_object
@dataclass(frozen=True, kw_only=True)
class ZeroOrderHold(FrequencyElement):
    """Sampler + zero-order hold of period T and computation delay τ_c, for continuous analysis.

    Parameters
    ----------
    period : float
        Sample period T, s (1 / sample rate in Hz).
    computation_delay : float
        τ_c, s (≥ 0), e.g. one frame for a read–compute–write cycle.
    input, output : str
        Signal names (equal names insert the hold on that wire).
    name : str
    """

    period: float
    computation_delay: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "period", check_positive(self.period, "sample period", "s"))
        object.__setattr__(
            self,
            "computation_delay",
            check_nonnegative(self.computation_delay, "computation delay", "s"),
        )

    @property
    def nyquist_frequency(self) -> float:
        """π/T, rad/s: the model is meaningful below it."""
        return float(np.pi / self.period)

    def response(self, omega: np.ndarray) -> np.ndarray:
        """``e^(−jω(T/2 + τ_c))·sinc(ωT/2)`` at ``omega`` (rad/s); complex, shape (n,)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        half = omega * self.period / 2.0
        return np.exp(-1j * omega * (self.period / 2.0 + self.computation_delay)) * np.sinc(
            half / np.pi
        )

    def pade(self, order: int) -> LinearSystem:
        """Rational model: (1 − R_n(sT))/(sT) in series with the Padé delay of τ_c, order n."""
        n = _check_order(order)
        c = pade_coefficients(n)
        odd = np.zeros(n + 1)
        odd[1::2] = c[1::2]
        num_asc = 2.0 * odd[1:]  # 2 Σ_{k odd} c_k p^(k−1), ascending powers of p
        num = np.trim_zeros(num_asc[::-1], "f")
        den = c[::-1]
        a, b, cc, d = zpk_abcd(np.roots(num), np.roots(den), num[0] / den[0])
        t = self.period
        hold = (a / t, b / t, cc, d)
        name = self.name or f"zoh.{self.output}"
        if self.computation_delay > 0.0:
            dl = pade(self.computation_delay, n, name=f"{name}.compute")
            hold = series(hold, (dl.A, dl.B, dl.C, dl.D))
        return siso_system(hold, input=self.input, output=self.output, state_prefix=name, name=name)


def discretize(
    system: LinearSystem,
    dt: float,
    *,
    method: Literal["zoh", "tustin"] = "zoh",
    prewarp: float | None = None,
) -> LinearSystem:
    """Discretise a continuous :class:`LinearSystem` with sample time ``dt``.

    Parameters
    ----------
    system : LinearSystem
        Continuous-time system (``dt is None``).
    dt : float
        Sample time T, s.
    method : {"zoh", "tustin"}
        ``'zoh'``: exact discretisation behind a zero-order hold; ``'tustin'``: bilinear map.
    prewarp : float or None
        Tustin only: frequency ω₀ (rad/s, 0 < ω₀ < π/T) where the discrete response equals the
        continuous one exactly.

    Returns
    -------
    LinearSystem
        Discrete system with ``dt`` set and the same signal and state names.
    """
    if system.is_discrete:
        raise ModelError(f"system {system.name!r} is already discrete (dt = {system.dt} s)")
    t = check_positive(dt, "sample time dt", "s")
    A, B, C, D = (np.array(m) for m in (system.A, system.B, system.C, system.D))
    n, m = B.shape
    if method == "zoh":
        if prewarp is not None:
            raise ModelError("prewarp applies to method='tustin' only")
        big = np.zeros((n + m, n + m))
        big[:n, :n], big[:n, n:] = A, B
        e = scipy.linalg.expm(big * t)
        Ad, Bd, Cd, Dd = e[:n, :n], e[:n, n:], C, D
    elif method == "tustin":
        if prewarp is None:
            c = 2.0 / t
        else:
            w0 = check_positive(prewarp, "prewarp frequency", "rad/s")
            if w0 * t >= np.pi:
                raise ModelError(
                    f"prewarp frequency {w0} rad/s must lie below the Nyquist frequency"
                    f" π/dt = {np.pi / t} rad/s"
                )
            c = w0 / np.tan(w0 * t / 2.0)
        M = np.linalg.solve(c * np.eye(n) - A, np.eye(n)) if n else np.zeros((0, 0))
        r = np.sqrt(2.0 * c)
        Ad, Bd, Cd, Dd = M @ (c * np.eye(n) + A), r * M @ B, r * C @ M, D + C @ M @ B
    else:
        raise ModelError(f"method must be 'zoh' or 'tustin'; got {method!r}")
    return LinearSystem(
        Ad, Bd, Cd, Dd, system.states, system.inputs, system.outputs, dt=t, name=system.name
    )


def _zoh_blocks(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(e^{Ah}, ∫₀^h e^{Aσ}dσ B) from one block exponential; h ≥ 0 in s."""
    n, m = B.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = A, B
    e = scipy.linalg.expm(big * h)
    return e[:n, :n], e[:n, n:]


def discretize_delayed(
    system: LinearSystem, dt: float, delay: float, *, tol: float = 1e-9
) -> tuple[LinearSystem, int]:
    """Exact zero-order-hold discretisation with an input delay (module docstring).

    Parameters
    ----------
    system : LinearSystem
        Continuous system (n states, m inputs, p outputs).
    dt : float
        Sample period T, s.
    delay : float
        τ ≥ 0, s: computation delay plus any transport delay between the computer and the
        plant's input (a pure delay commutes with the sampler and the plant).
    tol : float
        A fraction α within ``tol`` of 0 or 1 is taken as a whole frame.

    Returns
    -------
    (LinearSystem, int)
        The discrete system from v[k] = c[k − m] to y(kT) (n + m states when α > 0, else n;
        sample time ``dt``, same signal names) and the whole frames m: the full sampled system
        is ``z^{−m}`` times it.
    """
    if system.is_discrete:
        raise ModelError(f"system {system.name!r} is already discrete (dt = {system.dt} s)")
    t = check_positive(dt, "sample time dt", "s")
    tau = check_nonnegative(delay, "delay", "s")
    frames = tau / t
    whole = int(np.floor(frames + tol))
    alpha = frames - whole
    if alpha < tol:
        alpha = 0.0
    A, B, C, D = (np.array(m) for m in (system.A, system.B, system.C, system.D))
    n, m = B.shape
    if alpha == 0.0:
        Phi, Gam = _zoh_blocks(A, B, t)
        return (
            LinearSystem(
                Phi,
                Gam,
                C,
                D,
                system.states,
                system.inputs,
                system.outputs,
                dt=t,
                name=system.name,
            ),  # fmt: skip
            whole,
        )
    phi0, gam0 = _zoh_blocks(A, B, (1.0 - alpha) * t)
    phi_a, gam_a = _zoh_blocks(A, B, alpha * t)
    Phi = phi0 @ phi_a  # e^{A(1−α)T}·e^{AαT} = e^{AT}
    gam1 = phi0 @ gam_a
    Ad = np.zeros((n + m, n + m))
    Ad[:n, :n], Ad[:n, n:] = Phi, gam1
    Bd = np.vstack([gam0, np.eye(m)])
    Cd = np.hstack([C, D])
    Dd = np.zeros_like(D)
    prefix = system.name or "plant"
    states = tuple(system.states) + tuple(f"{prefix}.hold.{u}" for u in system.inputs)
    return (
        LinearSystem(
            Ad, Bd, Cd, Dd, states, system.inputs, system.outputs, dt=t, name=system.name
        ),  # fmt: skip
        whole,
    )


def bilinear_prototype(system: LinearSystem) -> LinearSystem:
    """The continuous system whose plain Tustin map at ``system.dt`` is ``system`` exactly.

    Parameters
    ----------
    system : LinearSystem
        A discrete system (``dt`` in s).

    Raises
    ------
    ModelError
        A continuous system, or a pole at z = −1 (no finite prototype).
    """
    if not system.is_discrete:
        raise ModelError(f"system {system.name!r} is continuous; bilinear_prototype needs dt")
    c = 2.0 / float(system.dt)
    A, B, C, D = (np.array(m) for m in (system.A, system.B, system.C, system.D))
    n = A.shape[0]
    if n == 0:
        return LinearSystem(A, B, C, D, (), system.inputs, system.outputs, name=system.name)
    ap = A + np.eye(n)
    if np.linalg.cond(ap) > 1e12:
        raise ModelError(
            f"discrete filter {system.name!r} has a pole at z = −1 (the Nyquist frequency):"
            " it has no continuous bilinear prototype"
        )
    inv = np.linalg.inv(ap)
    r = np.sqrt(2.0 * c)
    return LinearSystem(
        c * (A - np.eye(n)) @ inv, r * inv @ B, r * C @ inv, D - C @ inv @ B,
        system.states, system.inputs, system.outputs, name=system.name,
    )  # fmt: skip


def prewarp_scale(omega0: float, dt: float, *, what: str = "filter") -> float:
    """r = (ω₀T/2)/tan(ω₀T/2): prewarping at ω₀ is the plain Tustin map of H(r·s).

    Parameters
    ----------
    omega0 : float
        Prewarping frequency ω₀, rad/s.
    dt : float
        Sample period T, s.
    what : str
        What is prewarped (for the error message).

    Returns
    -------
    float
        The frequency scale r, dimensionless.

    Raises
    ------
    ModelError
        ω₀ at or above the Nyquist frequency π/T.
    """
    w0 = check_positive(omega0, f"{what} prewarp frequency", "rad/s")
    t = check_positive(dt, "sample time dt", "s")
    x = w0 * t / 2.0
    if x >= np.pi / 2.0:
        raise ModelError(
            f"{what}: frequency {w0:g} rad/s lies at or above the Nyquist frequency"
            f" π/T = {np.pi / t:g} rad/s of the {1 / t:g} Hz flight computer; it cannot be"
            " realised (or prewarped) as a discrete filter at that rate"
        )
    return float(x / np.tan(x))
