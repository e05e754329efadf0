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
bilinear map, scaled; their names are kept).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg

from ..errors import ModelError
from ..linsys import LinearSystem
from ._realize import check_nonnegative, check_positive, series, siso_system, zpk_abcd
from .delays import FrequencyElement, _check_order, pade, pade_coefficients

__all__ = ["ZeroOrderHold", "discretize"]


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
