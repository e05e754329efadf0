"""Multi-loop (simultaneous) disk margins and singular-value data of a square MIMO loop.

Setting (Seiler, Packard & Gahinet, "An introduction to disk margins", IEEE Control Systems
Magazine 40(5), 2020, §§ "Multiple-loop disk margins"; MATLAB ``diskmargin``): the p loops of L,
broken at p points (actuator inputs: L = K·G; sensor outputs: L = G·K), tolerate independent,
simultaneous multiplicative perturbations f_k in every channel, each in the disk D(α, σ) of
:mod:`rocketlin.analysis.disk`, as long as

    α < α_max = 1 / sup_ω μ_Δ(S(jω) + (σ − 1)/2 · I),    S = (I + L)⁻¹,

with μ_Δ the structured singular value for the diagonal complex structure Δ = diag(δ_1 … δ_p).
μ is bracketed at each frequency by

- the upper bound inf_D σ̄(D M D⁻¹) over positive diagonal D (Doyle 1982), a convex function of
  log D (Sezginer & Overton 1990): started from Osborne's balancing and minimised by
  Nelder–Mead. For p ≤ 3 complex scalar blocks it **equals** μ (Doyle 1982; Packard & Doyle,
  "The complex structured singular value", Automatica 29(1), 1993, §9), so the three-axis loop's
  margin is exact;
- the lower bound max over unitary diagonal Q of the spectral radius ρ(Q M) (μ equals this
  maximum for complex structures), maximised locally from the upper bound's singular vectors.

``alpha`` is 1/(upper bound): guaranteed (any smaller simultaneous disk is tolerated);
``alpha_lower_bound_gap`` reports the relative distance to 1/(lower bound).

The supremum over ω is taken on a grid clustered at the loop's lightly damped poles
(:func:`rocketlin.analysis.frequency_grid`), plus ω → ∞, followed by a bounded local
maximisation around the largest grid peaks. Meaningful only for a stable closed loop: the
closed-loop eigenvalues (delays as Padé of order ``pade_order``) are checked and reported.

Loop-at-a-time disk margins of channel k (the others closed) come from the same data: a
perturbation in channel k alone has μ = |M_kk|, so α_k = 1/sup_ω |(S + (σ − 1)/2)_kk|.

Singular-value data: σ(I + L) (σ_min ≥ 1/‖S‖ bounds the simultaneous additive distance to
instability) and σ(I + L⁻¹) (σ_min of it bounds the multiplicative inverse perturbation), as
in classical MIMO robustness analysis (Lehtomaki, Sandell & Athans, IEEE TAC 26(1), 1981).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import minimize, minimize_scalar

from .._frozen import value_object
from ..errors import AnalysisError, ModelError
from ..linsys import LinearSystem
from ._results import ToDict
from .disk import disk_from_alpha
from .grid import frequency_grid

__all__ = [
    "MultiloopDiskMargin",
    "SingularValueData",
    "multiloop_disk_margin",
    "mu_bounds",
    "singular_value_data",
]

_PADE_ORDER = 8
_N_PEAKS = 8
_X_BOUND = 30.0
_CYCLIC_TOL = 1e-9
_POLE_FLOOR = 1e-6  # rad/s
_SV_RANGE = (1e-2, 1e3)  # rad/s, default range of the singular-value data
_INV_COND = 1e12
_SIDES = ("input", "output", "points")


@value_object
@dataclass(frozen=True)
class MultiloopDiskMargin(ToDict):
    """Simultaneous disk margin of a p × p loop and the loop-at-a-time margins beside it.

    Attributes
    ----------
    at : tuple of str
        Break points (channels), the order of L's rows and columns.
    side : {"input", "output", "points"}
        Where the loop was broken: actuator inputs, sensor outputs or other named points.
    skew : float
        σ of the disks (0 balanced; 1 S-based; −1 T-based); dimensionless.
    alpha : float
        α_max from the μ upper bound (guaranteed); inf when μ is 0 everywhere; dimensionless.
    gain_margin_db : float
        Disk gain margin of α (every channel at once), dB.
    gain_interval : tuple of float
        (γ_min, γ_max): simultaneous independent gain variations tolerated in every channel.
    phase_margin_deg : float
        Simultaneous disk phase margin, deg.
    frequency : float
        ω (rad/s) of the worst case (inf for the high-frequency limit).
    mu_gap : float
        Relative gap (upper − lower)/upper of the μ bounds at ``frequency`` (0: exact).
    channel_alpha : tuple of float
        Loop-at-a-time α_k of each channel (the others closed), same skew.
    channel_gain_margin_db, channel_phase_margin_deg : tuple of float
        Their disk gain (dB) and phase (deg) margins.
    channel_frequency : tuple of float
        ω (rad/s) of each channel's worst case.
    stable : bool
        Closed loop stable (eigenvalues, delays as Padé of ``pade_order``).
    pade_order : int
        Padé order used for the stability check (0: no delay).
    """

    at: tuple[str, ...]
    side: str
    skew: float
    alpha: float
    gain_margin_db: float
    gain_interval: tuple[float, float]
    phase_margin_deg: float
    frequency: float
    mu_gap: float
    channel_alpha: tuple[float, ...]
    channel_gain_margin_db: tuple[float, ...]
    channel_phase_margin_deg: tuple[float, ...]
    channel_frequency: tuple[float, ...]
    stable: bool
    pade_order: int


@value_object
@dataclass(frozen=True)
class SingularValueData(ToDict):
    """Singular values of I + L and I + L⁻¹ over frequency (for σ plots).

    Attributes
    ----------
    at : tuple of str
    omega : ndarray, shape (n,)
        rad/s.
    sigma_i_plus_l : ndarray, shape (n, p)
        σ(I + L(jω)), descending.
    sigma_i_plus_l_inv : ndarray, shape (n, p)
        σ(I + L(jω)⁻¹), descending (inf where L is singular: κ(L) ≥ 1e12).
    """

    at: tuple[str, ...]
    omega: np.ndarray
    sigma_i_plus_l: np.ndarray
    sigma_i_plus_l_inv: np.ndarray

    def __post_init__(self) -> None:
        for name in ("omega", "sigma_i_plus_l", "sigma_i_plus_l_inv"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)


class _Loop:
    """A square loop: exact response callable, delay-free poles and a Padé state space."""

    def __init__(self, loop, *, delay: float, pade_order: int) -> None:
        if hasattr(loop, "open_loop"):  # TVCLoop
            loop = loop.open_loop
        if hasattr(loop, "augmented") and hasattr(loop, "response"):  # OpenLoop
            if delay:
                raise AnalysisError("multiloop_disk_margin: an OpenLoop carries its own delays")
            self.at = tuple(loop.at)
            self.response = _open_loop_response(loop)
            self.poles = loop.system.poles()
            self.dt = loop.system.dt
            self.has_delay = bool(loop.elements)
            self._state_space = (
                (lambda: loop.with_pade(pade_order)) if self.has_delay else (lambda: loop.system)
            )
        else:
            sys = _as_system(loop)
            if sys.ninputs != sys.noutputs or sys.ninputs == 0:
                raise AnalysisError(
                    f"multiloop_disk_margin: loop {sys.name!r} must be square; got "
                    f"{sys.noutputs} outputs × {sys.ninputs} inputs"
                )
            if not np.isfinite(delay) or delay < 0:
                raise AnalysisError(f"multiloop_disk_margin: delay must be ≥ 0 s; got {delay}")
            self.at = tuple(sys.inputs)
            self.dt = sys.dt
            self.poles = sys.poles()
            self.has_delay = delay > 0
            tau = float(delay)

            fast = _ModalResponse(sys)

            def response(omega):
                g = fast(omega)
                if tau:
                    g = g * np.exp(-1j * np.asarray(omega) * tau)[:, None, None]
                return g

            self.response = response
            self._state_space = lambda: _pade_input_delay(sys, tau, pade_order) if tau else sys
        if self.dt is not None:
            raise AnalysisError("multiloop_disk_margin: discrete-time loops are not supported")
        self.pade_order = pade_order if self.has_delay else 0

    def stable(self) -> bool:
        ss = self._state_space()
        p = ss.ninputs
        k = np.eye(p) + ss.D
        try:
            a_cl = ss.A - ss.B @ np.linalg.solve(k, ss.C)
        except np.linalg.LinAlgError as exc:
            raise AnalysisError("multiloop_disk_margin: I + L(∞) is singular") from exc
        if a_cl.size == 0:
            return True
        lam = np.linalg.eigvals(a_cl)
        scale = max(1.0, float(np.abs(a_cl).max()))
        bad = lam[lam.real >= 0.0]
        b_cl = ss.B @ np.linalg.inv(k)
        # a pole at s = 0 that the loop neither excites nor sees (PBH test) is a cyclic
        # coordinate (lateral position, roll angle of a loop without roll feedback): not a
        # closed-loop instability of L
        return all(abs(x) <= _CYCLIC_TOL * scale and _hidden(a_cl, b_cl, ss.C, x) for x in bad)

    def d_inf(self) -> np.ndarray:
        """L(∞) (delays do not change |·| of the limit but rotate it: use a large ω instead)."""
        ss = self._state_space()
        return ss.D


class _ModalResponse:
    """G(jω) = C V (jω − Λ)⁻¹ V⁻¹ B + D through the eigenvectors of A: O(n·p·m) per frequency.

    Used when V is well conditioned (κ(V) ≤ 1e8, so the rounding error stays below ~1e-8 of
    ‖C‖‖B‖/dist(jω, Λ)); otherwise the complex Schur form A = Q T Qᴴ and one triangular solve
    per frequency (backward stable, O(n²·m)).
    """

    def __init__(self, sys: LinearSystem) -> None:
        self.sys = sys
        self.modal = False
        self.schur = None
        if sys.nstates:
            lam, v = np.linalg.eig(sys.A)
            if np.linalg.cond(v) <= 1e8:
                self.modal = True
                self.lam = lam
                self.cv = sys.C @ v
                self.vb = np.linalg.solve(v, sys.B)
            else:
                t, q = scipy.linalg.schur(sys.A.astype(complex), output="complex")
                self.schur = (t, sys.C @ q, q.conj().T @ sys.B)

    def __call__(self, omega) -> np.ndarray:
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        if self.schur is not None:
            t, cq, qb = self.schur
            eye = np.eye(t.shape[0])
            out = np.empty((omega.size, cq.shape[0], qb.shape[1]), dtype=complex)
            for k, om in enumerate(omega):
                x = scipy.linalg.solve_triangular(1j * om * eye - t, qb, check_finite=False)
                out[k] = cq @ x
            return out + self.sys.D
        if not self.modal:
            return self.sys.frequency_response(omega)
        r = 1.0 / (1j * omega[:, None] - self.lam[None, :])
        return np.einsum("pn,wn,nm->wpm", self.cv, r, self.vb, optimize=True) + self.sys.D


def _open_loop_response(ol):
    """L(jω) of an OpenLoop, frequency elements exact (the formula of ``OpenLoop.response``)."""
    aug = _ModalResponse(ol.augmented)
    p = len(ol.at)

    def response(omega):
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        g = aug(omega)
        if not ol.elements:
            return -g
        delta = np.stack([e.response(omega) for e in ol.elements], axis=-1)
        ne = delta.shape[1]
        lhs = np.eye(ne)[None] - g[:, p:, p:] * delta[:, None, :]
        return -(
            g[:, :p, :p] + (g[:, :p, p:] * delta[:, None, :]) @ np.linalg.solve(lhs, g[:, p:, :p])
        )

    return response


def _hidden(a: np.ndarray, b: np.ndarray, c: np.ndarray, lam: complex) -> bool:
    """PBH: λ is uncontrollable from B or unobservable from C (rank tests, relative 1e-9)."""
    n = a.shape[0]
    m = lam * np.eye(n) - a
    tol = 1e-9 * max(1.0, np.linalg.norm(a, 2))
    ctrb = np.linalg.svd(np.hstack([m, b]), compute_uv=False)
    obsv = np.linalg.svd(np.vstack([m, c]), compute_uv=False)
    return bool(
        ctrb[n - 1] <= tol * max(1.0, np.linalg.norm(b, 2))
        or obsv[n - 1] <= tol * max(1.0, np.linalg.norm(c, 2))
    )


def _as_system(loop) -> LinearSystem:
    if isinstance(loop, LinearSystem):
        return loop
    if isinstance(loop, tuple) and len(loop) == 4:
        a, b, c, d = (np.atleast_2d(np.asarray(x, dtype=float)) for x in loop)
        p = d.shape[0]
        names = tuple(f"u{k}" for k in range(p))
        return LinearSystem(a, b, c, d, tuple(f"x{k}" for k in range(a.shape[0])), names, names)
    if hasattr(loop, "A") and hasattr(loop, "B"):
        try:
            return LinearSystem.from_control(loop)
        except ModelError as exc:
            raise AnalysisError(f"multiloop_disk_margin: loop rejected: {exc}") from exc
    try:
        import control

        if isinstance(loop, control.TransferFunction):
            return LinearSystem.from_control(control.ss(loop))
    except ImportError:  # pragma: no cover
        pass
    raise AnalysisError(
        "multiloop_disk_margin: loop must be an OpenLoop, TVCLoop, LinearSystem, "
        f"control.StateSpace/TransferFunction or (A, B, C, D); got {type(loop).__name__}"
    )


def _pade_input_delay(sys: LinearSystem, tau: float, order: int) -> LinearSystem:
    from ..blocks import ExactDelay
    from ..loops import connect

    blocks = [sys.renamed(inputs=[f"{u}#d" for u in sys.inputs])]
    for u in sys.inputs:
        blocks.append(ExactDelay(tau=tau, input=u, output=f"{u}#d").pade(order))
    return connect(blocks, inputs=list(sys.inputs), outputs=list(sys.outputs))


# --------------------------------------------------------------------------- μ bounds
def _osborne(m: np.ndarray, iters: int = 30) -> np.ndarray:
    """Log-scalings x (…, p) with D = diag(e^x) balancing |D M D⁻¹| (Osborne 1960), x₀ = 0.

    Entry (i, j) of D M D⁻¹ is m_ij·d_i/d_j; equalising the off-diagonal sums of row and column
    k multiplies d_k by √(column sum / row sum).
    """
    a = np.abs(m).copy()
    p = a.shape[-1]
    idx = np.arange(p)
    a[..., idx, idx] = 0.0
    x = np.zeros(a.shape[:-1])
    for _ in range(iters):
        for k in range(p):
            d = np.exp(x)
            col = np.sum(a[..., :, k] * d, axis=-1) / d[..., k]
            row = np.sum(a[..., k, :] / d, axis=-1) * d[..., k]
            ok = (col > 0) & (row > 0)
            ratio = np.where(ok, col, 1.0) / np.where(ok, row, 1.0)
            x[..., k] += 0.5 * np.log(ratio)
        x = x - x[..., :1]
    return x


def _scaled_norm(m: np.ndarray, x: np.ndarray) -> np.ndarray:
    d = np.exp(x)
    s = m * d[..., :, None] / d[..., None, :]
    return np.linalg.norm(s, ord=2, axis=(-2, -1))


def _upper(m: np.ndarray, x0: np.ndarray | None = None) -> tuple[float, np.ndarray]:
    """Optimised D-scaling bound inf_D σ̄(D M D⁻¹) of one p × p matrix and its log-scaling.

    With D = diag(e^x) and σ̄'s singular vectors u, v of D M D⁻¹, ∂σ̄/∂x_k = σ̄(|u_k|² − |v_k|²)
    (from D M D⁻¹ v = σ̄ u, uᴴ D M D⁻¹ = σ̄ vᴴ); L-BFGS-B on x (x₀ = 0 fixed, |x_k| ≤ 30) from Osborne's scaling,
    the smaller of the two values kept (the function is convex in x: Sezginer & Overton 1990).
    """
    p = m.shape[0]
    if x0 is None:
        x0 = _osborne(m[None])[0]
    if p == 1:
        return float(abs(m[0, 0])), x0

    def f(y):
        d = np.exp(np.concatenate([[0.0], y]))
        u, sv, vh = np.linalg.svd(m * d[:, None] / d[None, :])
        g = sv[0] * (np.abs(u[:, 0]) ** 2 - np.abs(vh[0]) ** 2)
        return float(sv[0]), g[1:]

    f0 = f(x0[1:])[0]
    off = m - np.diag(np.diag(m))
    if not np.any(off):
        return float(np.max(np.abs(np.diag(m)))), x0
    # bounded: a reducible (block-triangular) M drives D to infinity, the bound to its limit
    res = minimize(
        f,
        np.clip(x0[1:], -_X_BOUND, _X_BOUND),
        jac=True,
        method="L-BFGS-B",
        bounds=[(-_X_BOUND, _X_BOUND)] * (p - 1),
        options={"ftol": 1e-13, "gtol": 1e-10 * max(f0, 1e-300), "maxiter": 200},
    )
    if res.fun < f0:
        return float(res.fun), np.concatenate([[0.0], res.x])
    return float(f0), x0


def _lower(m: np.ndarray, x: np.ndarray) -> float:
    """max over diagonal unitary Q of ρ(QM), started from the scaled matrix's singular vectors."""
    p = m.shape[0]
    if p == 1:
        return float(abs(m[0, 0]))
    d = np.exp(x)
    u, _, vh = np.linalg.svd(m * d[:, None] / d[None, :])
    # worst Δ direction: δ_k = v_k / u_k (phases), from σ̄'s singular vectors
    starts = [np.angle(vh[0].conj()) - np.angle(u[:, 0]), np.zeros(p)]
    rho = lambda th: float(np.max(np.abs(np.linalg.eigvals(np.exp(1j * th)[:, None] * m))))  # noqa: E731
    best = max(rho(s) for s in starts)
    for s in starts:
        res = minimize(
            lambda t: -rho(np.concatenate([[0.0], t])),
            (s - s[0])[1:],
            method="Nelder-Mead",
            options={"xatol": 1e-10, "fatol": 1e-14},
        )
        best = max(best, -res.fun)
    return best


def mu_bounds(m: np.ndarray) -> tuple[float, float]:
    """(lower, upper) bounds of μ of a square complex matrix for diagonal complex scalar Δ.

    Parameters
    ----------
    m : array_like, shape (p, p)

    Returns
    -------
    tuple of float
        Equal (to optimiser tolerance) for p ≤ 3 (module docstring).
    """
    m = np.asarray(m, dtype=complex)
    if m.ndim != 2 or m.shape[0] != m.shape[1]:
        raise AnalysisError(f"mu_bounds: matrix must be square; got shape {m.shape}")
    ub, x = _upper(m)
    return min(_lower(m, x), ub), ub


# --------------------------------------------------------------------------- margins
def _m_of(lw: np.ndarray, c: float) -> np.ndarray:
    p = lw.shape[-1]
    eye = np.eye(p)
    return np.linalg.inv(eye + lw) + c * eye


def multiloop_disk_margin(
    loop,
    *,
    skew: float = 0.0,
    delay: float = 0.0,
    omega: Sequence[float] | None = None,
    side: str = "points",
    pade_order: int = _PADE_ORDER,
) -> MultiloopDiskMargin:
    """Simultaneous multi-loop disk margin of a square loop (module docstring).

    Parameters
    ----------
    loop : OpenLoop, TVCLoop, LinearSystem, control.StateSpace, control.TransferFunction or (A, B, C, D)
        The p × p loop L, 1 + L convention (rocketlin's :func:`rocketlin.loops.break_loop`).
    skew : float
        σ of the disks; 0 for balanced disk margins; dimensionless.
    delay : float
        Exact delay τ in every channel, s (not for an OpenLoop, which carries its own).
    omega : sequence of float, optional
        Frequencies in rad/s to search instead of the pole-clustered grid; no local
        refinement is then done (use it to compare with other tools on one grid).
    side : {"input", "output", "points"}
        Label of the break points (reports).
    pade_order : int
        Order of the Padé models of the delays in the closed-loop stability check.

    Returns
    -------
    MultiloopDiskMargin

    Raises
    ------
    AnalysisError
        A loop that is not square or not continuous, a non-finite skew, a bad delay.
    """
    if not np.isfinite(skew):
        raise AnalysisError(f"multiloop_disk_margin: skew must be finite; got {skew}")
    if side not in _SIDES:
        raise AnalysisError(f"multiloop_disk_margin: side must be one of {_SIDES}; got {side!r}")
    lp = _Loop(loop, delay=delay, pade_order=pade_order)
    c = 0.5 * (float(skew) - 1.0)
    p = len(lp.at)
    refine = omega is None
    w = _grid(lp) if omega is None else np.sort(np.asarray(omega, dtype=float))
    if w.size == 0 or np.any(~np.isfinite(w)) or np.any(w < 0):
        raise AnalysisError("multiloop_disk_margin: omega must be finite frequencies ≥ 0 rad/s")
    m = _m_of(lp.response(w), c)
    # cheap upper bound on the whole grid (Osborne scaling), then optimised near the peaks
    x = _osborne(m)
    ub = _scaled_norm(m, x)
    diag = np.abs(np.diagonal(m, axis1=1, axis2=2))  # (n, p): loop-at-a-time
    m_inf = _m_inf(lp, c)
    # max over the grid of the optimised bound: the Osborne bound is larger at every point, so
    # points are optimised in its descending order until it falls below the best value found
    opt = np.full(w.size, -np.inf)
    for i in np.argsort(ub)[::-1]:
        if ub[i] <= opt.max():
            break
        opt[i] = _upper(m[i], x[i])[0]
    opt = np.where(np.isfinite(opt), opt, ub * 0.0)  # unoptimised points: below the maximum
    best, best_w = -1.0, np.nan
    for i in _peaks(np.where(opt > 0, opt, 0.0), _N_PEAKS):
        val = float(opt[i])
        if val > best:
            best, best_w = val, float(w[i])
        if refine and 0 < i < w.size - 1:
            val, wi = _refine_mu(lp, c, w[i - 1], w[i + 1], val, float(w[i]), m[i], x[i])
            if val > best:
                best, best_w = val, wi
    inf_val = _upper(m_inf)[0]
    if inf_val > best:
        best, best_w = inf_val, np.inf
    m_best = m_inf if not np.isfinite(best_w) else _m_of(lp.response(np.array([best_w])), c)[0]
    lo, hi = mu_bounds(m_best)
    gap = (hi - lo) / hi if hi > 0 else 0.0
    alpha = 1.0 / best if best > 0 else np.inf
    gm, interval, pm = disk_from_alpha(alpha, skew)
    ch_alpha, ch_gm, ch_pm, ch_w = [], [], [], []
    for k in range(p):
        vals = diag[:, k]
        i = int(np.argmax(vals))
        peak, wk = float(vals[i]), float(w[i])
        if refine and 0 < i < w.size - 1:
            peak, wk = _refine(
                lambda om, k=k: float(abs(_m_of(lp.response(np.array([om])), c)[0][k, k])),
                w[i - 1],
                w[i + 1],
                peak,
                wk,
            )
        if abs(m_inf[k, k]) > peak:
            peak, wk = float(abs(m_inf[k, k])), np.inf
        a_k = 1.0 / peak if peak > 0 else np.inf
        g_k, _, p_k = disk_from_alpha(a_k, skew)
        ch_alpha.append(float(a_k))
        ch_gm.append(g_k)
        ch_pm.append(p_k)
        ch_w.append(wk)
    return MultiloopDiskMargin(
        at=lp.at,
        side=side,
        skew=float(skew),
        alpha=float(alpha),
        gain_margin_db=gm,
        gain_interval=interval,
        phase_margin_deg=pm,
        frequency=float(best_w),
        mu_gap=float(max(gap, 0.0)),
        channel_alpha=tuple(ch_alpha),
        channel_gain_margin_db=tuple(ch_gm),
        channel_phase_margin_deg=tuple(ch_pm),
        channel_frequency=tuple(ch_w),
        stable=lp.stable(),
        pade_order=lp.pade_order,
    )


def singular_value_data(
    loop, *, delay: float = 0.0, omega: Sequence[float] | None = None
) -> SingularValueData:
    """σ(I + L(jω)) and σ(I + L(jω)⁻¹) on ``omega`` (default: the pole-clustered grid).

    Parameters
    ----------
    loop : as :func:`multiloop_disk_margin`
    delay : float
        Exact delay in every channel, s.
    omega : sequence of float, optional
        rad/s; default a grid over 0.01–1000 rad/s clustered at the lightly damped poles.
    """
    lp = _Loop(loop, delay=delay, pade_order=_PADE_ORDER)
    if omega is None:
        lo, hi = _SV_RANGE
        w = _grid(lp, omega_min=lo, omega_max=hi, points_per_decade=40.0)
    else:
        w = np.asarray(omega, dtype=float)
    lw = lp.response(w)
    eye = np.eye(len(lp.at))
    s1 = np.linalg.svd(eye + lw, compute_uv=False)
    s2 = np.full_like(s1, np.inf)
    # L⁻¹ only where L is numerically invertible (a sensor-output loop with more sensors than
    # actuators has rank L ≤ number of actuators: σ(I + L⁻¹) is inf, i.e. not defined)
    ok = np.linalg.cond(lw) < _INV_COND
    if np.any(ok):
        s2[ok] = np.linalg.svd(eye + np.linalg.inv(lw[ok]), compute_uv=False)
    return SingularValueData(lp.at, w, s1, s2)


# --------------------------------------------------------------------------- helpers
def _grid(lp: _Loop, **kw) -> np.ndarray:
    # integrators (roll angle, drift) come out of eig as ±√ε-sized poles: not a frequency scale
    poles = lp.poles[np.abs(lp.poles) > _POLE_FLOOR] if lp.poles.size else lp.poles
    kw.setdefault("points_per_decade", 60.0)
    return frequency_grid(poles if poles.size else np.array([1.0]), **kw)


def _m_inf(lp: _Loop, c: float) -> np.ndarray:
    p = len(lp.at)
    d = lp.d_inf()
    if lp.has_delay and np.any(d != 0):
        # a delayed feedthrough rotates with ω: the limit has no value; use the delay-free bound
        return np.eye(p) * 0.0
    return np.linalg.inv(np.eye(p) + d) + c * np.eye(p)


def _peaks(v: np.ndarray, n: int) -> list[int]:
    if v.size < 3:
        return list(range(v.size))
    k = np.arange(1, v.size - 1)
    idx = k[(v[k] >= v[k - 1]) & (v[k] >= v[k + 1])]
    idx = np.concatenate([idx, [0, v.size - 1]]).astype(int)
    return [int(i) for i in idx[np.argsort(v[idx])[::-1][:n]]]


def _refine_mu(lp, c, lo, hi, val, w0, m0, x0) -> tuple[float, float]:
    """Local maximum of the optimised μ bound in (lo, hi): maximise σ̄(D M(ω) D⁻¹) over ω at the
    D optimised at the current point (an upper bound of the bound, cheap), re-optimise D there;
    twice."""
    _, x = _upper(m0, x0)
    best, best_w = val, w0
    for _ in range(2):
        d = np.exp(x)

        def fixed(om, d=d):
            mm = _m_of(lp.response(np.array([om])), c)[0]
            return float(np.linalg.norm(mm * d[:, None] / d[None, :], 2))

        res = minimize_scalar(
            lambda om: -fixed(om),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-7 * max(w0, 1e-12)},
        )
        mm = _m_of(lp.response(np.array([res.x])), c)[0]
        v, x = _upper(mm, x)
        if v > best:
            best, best_w = v, float(res.x)
    return best, best_w


def _refine(f, lo: float, hi: float, val: float, w0: float) -> tuple[float, float]:
    res = minimize_scalar(
        lambda om: -f(om),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-7 * max(w0, 1e-12)},
    )
    if -res.fun > val:
        return float(-res.fun), float(res.x)
    return val, w0
