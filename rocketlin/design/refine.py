"""Numerical refinement of gains and shared filters over several loops at once (scipy).

Decision variables: the free filter parameters (:class:`FilterParameters`, shared by every
loop: the vehicle file has one filter list) and a table of free gains, one row per (axis, slice)
(:class:`GainStructure`). Each :class:`DesignPoint` is a loop (its :class:`LoopChannels`) whose
gains are a function of the table: its own row for a slice, an interpolation of neighbouring rows
for a point between slices (how the schedule will be flown).

For a candidate y the surrogate (:mod:`rocketlin.design.surrogate`) gives every point's
normalised criterion slacks s_i(y) and rigid crossover ω_c(y). Two stages:

1. **margin**: maximise Σ_p min(t_p, 0) + w·min_p t_p, where t_p = min_i s_i(y) − r_p is the
   worst slack of point p (r_p a per-point reserve) — the sum of the points' violations, so that
   one hopeless point does not freeze the others, plus a weight w = 0.2 on the overall worst slack
   (a maximin once every point is met) — over every criterion of every point plus, at slice points, bounds on the rigid closed loop of
   :mod:`rocketlin.design.rigid` (natural frequency ω_n = √(μ_c kp − μ_α) ≥ ω_min as
   log(ω_n/ω_min)/log 2 ≥ t, damping ratio ζ = μ_c kd/(2ω_n) within [ζ_min, ζ_max]) so that the
   robust optimum is not a degenerate law (rate damping alone, or no control). If the worst slack t*
   stays negative the targets are infeasible for this structure: the result is the closest design (the
   one whose worst violation is smallest) and its binding criterion.
2. **bandwidth**: maximise the mean of log ω_c over the slice points subject to
   s_i(y) − r_p ≥ min(reserve, t*) — the widest rigid bandwidth that still meets the criteria.

Both are solved by sequential linear programming with a trust region (each step the linear
program of the linearised problem, ``scipy.optimize.linprog`` with HiGHS; the step is accepted
when the true improvement is at least a tenth of the predicted one, the region grows after good
steps and shrinks after bad ones: the classical SLP for minimax problems, e.g. Fletcher,
*Practical Methods of Optimization*, 2nd ed., ch. 14). Jacobians are forward differences that
exploit the sparsity (a gain row only moves the points that use it). Each mode keeps the
stabilisation (gain or phase) it has at the start of a refinement, which keeps the slacks
continuous (:func:`rocketlin.design.surrogate.grid_margins` ``intents``); the slacks are still
only piecewise smooth, so the result is always re-verified by the margins engine by the caller.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.optimize import linprog, minimize

from .._frozen import value_object
from ..errors import ModelError
from ..vehicle.model import AxisGains, Criteria, FilterSpec
from ._results import ToDict
from .channels import LoopChannels
from .law import DesignLaw
from .surrogate import GridMargins, grid_margins
from .tuning import FilterParameters, GainStructure

__all__ = ["DesignPoint", "RefineResult", "refine", "initial_gains"]

_H = 1e-4  # forward-difference step in log coordinates
_GAIN_SPAN = np.log(100.0)  # gains may move by ×/÷ 100 from their start


@dataclass(frozen=True, eq=False)
class DesignPoint:
    """A loop whose gains follow from the gain table.

    Attributes
    ----------
    channels : LoopChannels
    rows : tuple of int
        Table rows the gains depend on.
    blend : callable
        ``blend(table) -> free-gain values`` (linear), ``table`` of shape (n_rows, n_free).
    kind : {"slice", "midpoint", "dispersed"}
        A ``"dispersed"`` point (a dispersed case of a slice, the slice's gains) is judged
        against the dispersed criteria (``Criteria.dispersed_*``).
    label : str
    """

    channels: LoopChannels
    rows: tuple[int, ...]
    blend: Callable[[np.ndarray], np.ndarray]
    kind: Literal["slice", "midpoint", "dispersed"] = "slice"
    label: str = ""

    @classmethod
    def at_row(cls, channels: LoopChannels, row: int, *, label: str = "") -> DesignPoint:
        """A slice point using table row ``row``."""
        return cls(
            channels, (row,), lambda table: table[row], "slice", label or channels.slice_name
        )


@value_object
@dataclass(frozen=True)
class RefineResult(ToDict):
    """Outcome of :func:`refine`.

    Attributes
    ----------
    filters : tuple of FilterSpec
    table : ndarray, shape (n_rows, n_free)
        Free gains (linear values) per row.
    laws : tuple of DesignLaw
        Law of each point.
    margins : tuple of GridMargins
        Surrogate margins of each point.
    worst_slack : float
        Smallest normalised slack (dimensionless) over all points (≥ 0: every criterion met
        on the surrogate).
    stage1_slack : float
        t*, the normalised slack (dimensionless) reached by the margin stage.
    evaluations : int
        Surrogate evaluations used.
    message : str
    """

    filters: tuple[FilterSpec, ...]
    table: np.ndarray
    laws: tuple[DesignLaw, ...]
    margins: tuple[GridMargins, ...] = field(repr=False)
    worst_slack: float
    stage1_slack: float
    evaluations: int
    message: str

    def to_dict(self) -> dict:
        """Plain data (margins summarised by their worst verdict)."""
        return {
            "filters": [dict(kind=f.kind, path=f.path, **dict(f.params)) for f in self.filters],
            "table": self.table.tolist(),
            "worst_slack": self.worst_slack,
            "stage1_slack": self.stage1_slack,
            "evaluations": self.evaluations,
            "message": self.message,
        }


class _Problem:
    """Evaluation of slacks and crossovers for a decision vector, with caching."""

    def __init__(
        self, points, fparams, structure, criteria, table0, reserves, min_frequency, zeta_range
    ):
        self.points = list(points)
        self.fp = fparams
        self.gs = structure
        self.criteria = criteria
        self.shape = np.asarray(table0).shape
        self.reserves = np.asarray(reserves, dtype=float)
        self.wmin = np.asarray(min_frequency, dtype=float)
        self.zeta_range = zeta_range
        self.cache: dict = {}
        self.evaluations = 0
        law0 = [self.law(p, fparams.x0, np.log(table0)) for p in self.points]
        gm0 = [
            grid_margins(p.channels, lw, criteria, dispersed=p.kind == "dispersed")
            for p, lw in zip(self.points, law0, strict=True)
        ]
        # each mode keeps the stabilisation it has at the start (continuous slacks)
        self.intents = [{name: stab for name, stab, _, _ in g.modes} for g in gm0]
        self.sizes = [
            len(g.verdicts) + 3 * (p.kind == "slice") for p, g in zip(self.points, gm0, strict=True)
        ]
        self.offsets = np.cumsum([0, *self.sizes])
        self.nf = fparams.size
        self.ng = int(np.prod(self.shape))

    def split(self, y):
        return y[: self.nf], y[self.nf : self.nf + self.ng].reshape(self.shape)

    def law(self, point: DesignPoint, xf, lg) -> DesignLaw:
        values = point.blend(np.exp(lg))
        return DesignLaw(self.gs.gains(values, point.channels.rigid), self.fp.specs(xf))

    def point_eval(
        self, k: int, xf, lg, *, stability: bool = True
    ) -> tuple[np.ndarray, float, GridMargins]:
        p = self.points[k]
        key = (k, xf.tobytes(), np.exp(lg)[list(p.rows)].tobytes(), stability)
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        self.evaluations += 1
        law = self.law(p, xf, lg)
        gm = grid_margins(
            p.channels,
            law,
            self.criteria,
            dispersed=p.kind == "dispersed",
            intents=self.intents[k],
            stability=stability,
        )
        wc = gm.rigid_crossover
        logwc = float(np.log(wc)) if np.isfinite(wc) and wc > 0 else np.log(1e-3)
        if gm.stable:
            s = np.array([v.slack for v in gm.verdicts]) - self.reserves[k]
            if p.kind == "slice":
                s = np.append(
                    s, placement_slacks(p.channels.rigid, law.gains, self.wmin[k], self.zeta_range)
                )
        else:
            s = np.full(self.sizes[k], gm.merit - self.reserves[k])
        if s.size != self.sizes[k]:
            s = np.full(self.sizes[k], min(float(s.min(initial=0.0)), -1.0))
        out = (s, logwc, gm)
        self.cache[key] = out
        return out

    def evaluate(self, y):
        xf, lg = self.split(np.asarray(y, dtype=float))
        s = np.empty(self.offsets[-1])
        lw = np.zeros(len(self.points))
        for k in range(len(self.points)):
            sk, wk, _ = self.point_eval(k, xf, lg)
            s[self.offsets[k] : self.offsets[k + 1]] = sk
            lw[k] = wk
        return s, lw

    def jacobian(self, y):
        y = np.asarray(y, dtype=float)
        xf, lg = self.split(y)
        base = [self.point_eval(k, xf, lg) for k in range(len(self.points))]
        n = self.nf + self.ng
        J = np.zeros((self.offsets[-1], n))
        W = np.zeros((len(self.points), n))
        stable = [b[2].stable for b in base]
        for j in range(self.nf):
            xp = xf.copy()
            xp[j] += _H
            for k in range(len(self.points)):
                sk, wk, _ = self.point_eval(k, xp, lg, stability=not stable[k])
                J[self.offsets[k] : self.offsets[k + 1], j] = (sk - base[k][0]) / _H
                W[k, j] = (wk - base[k][1]) / _H
        for r in range(self.shape[0]):
            users = [k for k, p in enumerate(self.points) if r in p.rows]
            for c in range(self.shape[1]):
                lp = lg.copy()
                lp[r, c] += _H
                col = self.nf + r * self.shape[1] + c
                for k in users:
                    sk, wk, _ = self.point_eval(k, xf, lp, stability=not stable[k])
                    J[self.offsets[k] : self.offsets[k + 1], col] = (sk - base[k][0]) / _H
                    W[k, col] = (wk - base[k][1]) / _H
        return J, W


def placement_slacks(
    rigid, gains: AxisGains, min_frequency: float, zeta_range: tuple[float, float]
) -> np.ndarray:
    """Normalised slacks of the rigid placement bounds, shape (3,): ω_n ≥ ω_min as
    log(ω_n/ω_min)/log 2, and ζ ≥ ζ_min, ζ ≤ ζ_max relative to the bound.

    Parameters
    ----------
    rigid : RigidPlant
        Rigid-body parameters of the slice (μ_α 1/s², μ_c 1/s²).
    gains : AxisGains
        The law's gains.
    min_frequency : float
        Floor on the rigid closed-loop natural frequency, rad/s.
    zeta_range : (float, float)
        Bounds on the rigid closed-loop damping ratio (dimensionless).
    """
    w2 = rigid.mu_c * gains.kp - rigid.mu_alpha
    if w2 <= 0.0:
        return np.full(3, -1.0 + w2 / max(abs(rigid.mu_alpha), rigid.mu_c * gains.kp, 1e-12))
    wn = np.sqrt(w2)
    zeta = rigid.mu_c * gains.kd / (2.0 * wn)
    zmin, zmax = zeta_range
    return np.array(
        [np.log(wn / min_frequency) / np.log(2.0), (zeta - zmin) / zmin, (zmax - zeta) / zmax]
    )


def refine(
    points: Sequence[DesignPoint],
    filters: FilterParameters,
    structure: GainStructure,
    table0: np.ndarray,
    criteria: Criteria,
    *,
    objective: Literal["bandwidth", "margin"] = "bandwidth",
    reserve: float = 0.02,
    point_reserves: Sequence[float] | None = None,
    min_frequency: float | Sequence[float] = 0.3,
    zeta_range: tuple[float, float] = (0.3, 2.0),
    max_iterations: int = 60,
) -> RefineResult:
    """Refine the gain table and the free filter parameters (module docstring).

    Parameters
    ----------
    points : sequence of DesignPoint
    filters : FilterParameters
    structure : GainStructure
    table0 : ndarray, shape (n_rows, structure.size)
        Starting free gains (linear values, > 0).
    criteria : Criteria
    objective : {"bandwidth", "margin"}
    reserve : float
        Normalised slack kept beyond the requirements on the surrogate (0.02 ≈ 0.12 dB, 0.6°).
    point_reserves : sequence of float, optional
        Extra reserve per point (e.g. surrogate-vs-engine discrepancies found by verification).
    min_frequency : float or sequence of float
        Floor on the rigid closed-loop natural frequency √(μ_c·kp − μ_α) of each slice point,
        rad/s (keeps the attitude loop from degenerating into rate damping alone).
    zeta_range : (float, float)
        Bounds on the rigid closed-loop damping ratio μ_c·kd/(2ω_n) at slice points.
    max_iterations : int
        SLP iterations per stage.
    """
    table0 = np.asarray(table0, dtype=float)
    if table0.ndim != 2 or table0.shape[1] != structure.size or np.any(table0 <= 0):
        raise ModelError(
            f"refine: table0 must have shape (n_rows, {structure.size}) with positive gains;"
            f" got shape {table0.shape}"
        )
    if objective not in ("bandwidth", "margin"):
        raise ModelError(f"refine: objective must be 'bandwidth' or 'margin'; got {objective!r}")
    npts = len(points)
    extra = np.zeros(npts) if point_reserves is None else np.asarray(point_reserves, float)
    wmin = np.broadcast_to(np.asarray(min_frequency, dtype=float), (npts,))
    prob = _Problem(
        points, filters, structure, criteria, table0, reserve + extra, wmin, tuple(zeta_range)
    )
    lg0 = np.log(table0)
    y0 = np.concatenate([filters.x0, lg0.ravel()])
    bounds = list(zip(filters.lower, filters.upper, strict=True)) + [
        (v - _GAIN_SPAN, v + _GAIN_SPAN) for v in lg0.ravel()
    ]
    slice_idx = np.array([k for k, p in enumerate(points) if p.kind == "slice"], dtype=int)

    lower = np.array([b[0] for b in bounds])
    upper = np.array([b[1] for b in bounds])
    y1, t1, it1 = _slp_maximin(prob, y0, lower, upper, max_iterations)
    message = f"margin stage: {it1} iterations, worst slack {t1:.4f}"
    y = y1
    if objective == "bandwidth" and slice_idx.size and t1 >= 0.0:
        y, it2 = _slp_bandwidth(prob, y1, lower, upper, slice_idx, min(0.0, t1), max_iterations)
        message += f"; bandwidth stage: {it2} iterations"
    xf, lg = prob.split(y)
    laws = tuple(prob.law(p, xf, lg) for p in points)
    margins = tuple(prob.point_eval(k, xf, lg)[2] for k in range(npts))
    return RefineResult(
        filters=filters.specs(xf),
        table=np.exp(lg),
        laws=laws,
        margins=margins,
        worst_slack=float(prob.evaluate(y)[0].min()),
        stage1_slack=t1,
        evaluations=prob.evaluations,
        message=message,
    )


_GLOBAL_WEIGHT = 0.2  # weight of the worst slack beside the sum of per-point violations


def _merit(s: np.ndarray, offsets: np.ndarray) -> float:
    """Σ_p min(worst slack of point p, 0) + w·(worst slack overall) (module docstring)."""
    worst = np.array([s[a:b].min() for a, b in zip(offsets[:-1], offsets[1:], strict=True)])
    return float(np.minimum(worst, 0.0).sum() + _GLOBAL_WEIGHT * worst.min())


def _lp_step(J, s, floor_or_none, grad, rho, lo, hi, offsets=None):
    """Solve the trust-region LP of one SLP iteration; returns (step, predicted merit)."""
    n = J.shape[1]
    dlo = np.maximum(-rho, lo)
    dhi = np.minimum(rho, hi)
    if floor_or_none is None:
        # max Σ_p v_p + w·τ s.t. v_p ≤ s_i + J_iΔ (i of point p), v_p ≤ 0, τ ≤ s_i + J_iΔ
        P = len(offsets) - 1
        m = J.shape[0]
        owner = np.zeros((m, P))
        for p in range(P):
            owner[offsets[p] : offsets[p + 1], p] = 1.0
        c = np.r_[np.zeros(n), -np.ones(P), -_GLOBAL_WEIGHT]
        A = np.vstack([
            np.hstack([-J, owner, np.zeros((m, 1))]),
            np.hstack([-J, np.zeros((m, P)), np.ones((m, 1))]),
        ])  # fmt: skip
        b = np.concatenate([s, s])
        bounds = [*zip(dlo, dhi, strict=True)] + [(None, 0.0)] * P + [(None, None)]
        res = linprog(c, A_ub=A, b_ub=b, bounds=bounds, method="highs")
        if res.status != 0:
            return np.zeros(n), _merit(s, offsets)
        return res.x[:n], float(-res.fun)
    # bandwidth: max grad·Δ s.t. s + JΔ ≥ floor
    res = linprog(-grad, A_ub=-J, b_ub=s - floor_or_none, bounds=list(zip(dlo, dhi, strict=True)),
                  method="highs")  # fmt: skip
    if res.status != 0:
        return np.zeros(n), 0.0
    return res.x, float(grad @ res.x)


def _slp_maximin(prob: _Problem, y0, lower, upper, max_iterations):
    """Sequential linear programming with a trust region on the merit Σ_p min(t_p, 0) + w·t
    (t_p the worst slack of point p, t the worst overall); returns (y, t, iterations)."""
    y = np.asarray(y0, dtype=float)
    off = prob.offsets
    phi = _merit(prob.evaluate(y)[0], off)
    rho = 0.25
    it = 0
    for it in range(1, max_iterations + 1):  # noqa: B007 (it is returned)
        s, _ = prob.evaluate(y)
        J, _ = prob.jacobian(y)
        step, pred = _lp_step(J, s, None, None, rho, lower - y, upper - y, off)
        predicted = pred - phi
        if predicted <= 1e-6:
            break
        y_new = np.clip(y + step, lower, upper)
        phi_new = _merit(prob.evaluate(y_new)[0], off)
        actual = phi_new - phi
        if actual > 0.1 * predicted:
            y, phi = y_new, phi_new
            if actual > 0.6 * predicted:
                rho = min(2.0 * rho, 1.0)
        else:
            rho *= 0.3
        if rho < 1e-4:
            break
    return y, float(prob.evaluate(y)[0].min()), it


def _slp_bandwidth(prob: _Problem, y0, lower, upper, slice_idx, floor, max_iterations):
    """SLP with a trust region: maximise mean log ω_c keeping every slack ≥ ``floor``."""
    y = np.asarray(y0, dtype=float)

    def value(yy):
        s, lw = prob.evaluate(yy)
        return float(np.mean(lw[slice_idx])), float(s.min())

    f, _ = value(y)
    rho = 0.1
    it = 0
    for it in range(1, max_iterations + 1):  # noqa: B007 (it is returned)
        s, _ = prob.evaluate(y)
        J, W = prob.jacobian(y)
        grad = np.mean(W[slice_idx], axis=0)
        step, pred = _lp_step(J, s, floor, grad, rho, lower - y, upper - y)
        if pred <= 1e-6:
            break
        y_new = np.clip(y + step, lower, upper)
        f_new, s_min = value(y_new)
        gain = f_new - f
        if s_min >= floor - 1e-6 and gain > 0.1 * pred:
            y, f = y_new, f_new
            if gain > 0.6 * pred:
                rho = min(2.0 * rho, 1.0)
        else:
            rho *= 0.3
        if rho < 1e-4:
            break
    return y, it


def initial_gains(
    channels: LoopChannels,
    filters: Sequence[FilterSpec],
    structure: GainStructure,
    criteria: Criteria,
    candidates: Sequence[AxisGains],
    *,
    min_frequency: float = 0.3,
    zeta_range: tuple[float, float] = (0.3, 2.0),
    max_evaluations: int = 150,
    starts: int = 2,
) -> tuple[np.ndarray, GridMargins]:
    """Best of ``candidates`` (e.g. rigid placements) on the surrogate, the best ``starts`` of them
    polished by Nelder–Mead on the free gains with the filters fixed; returns (free-gain values,
    surrogate margins).

    The score is the surrogate merit, capped by the placement slacks of :func:`refine`.

    Parameters
    ----------
    channels : LoopChannels
        The loop's unit-gain channels at one slice.
    filters : sequence of FilterSpec
        The filters, fixed.
    structure : GainStructure
        Which gains are free.
    criteria : Criteria
        Required margins (dB, deg, s).
    candidates : sequence of AxisGains
        Starting gains (e.g. rigid placements).
    min_frequency : float
        Floor on the rigid closed-loop natural frequency, rad/s.
    zeta_range : (float, float)
        Bounds on the rigid closed-loop damping ratio (dimensionless).
    max_evaluations : int
        Surrogate evaluations allowed to each Nelder–Mead polish.
    starts : int
        Number of best candidates polished.
    """
    filters = tuple(filters)

    def score(lv):
        g = structure.gains(np.exp(lv), channels.rigid)
        gm = grid_margins(channels, DesignLaw(g, filters), criteria)
        m = gm.merit
        if gm.stable:
            m = min(m, float(placement_slacks(channels.rigid, g, min_frequency, zeta_range).min()))
        return m, gm

    scored = []
    for cand in candidates:
        lv = np.log(np.maximum(structure.values(cand), 1e-9))
        scored.append((score(lv)[0], lv))
    scored.sort(key=lambda x: -x[0])
    best = scored[0]
    for _, lv0 in scored[:starts]:
        res = minimize(
            lambda lv: -score(lv)[0],
            lv0,
            method="Nelder-Mead",
            options={"maxfev": max_evaluations, "xatol": 1e-3, "fatol": 1e-4},
        )
        if -res.fun > best[0]:
            best = (-res.fun, res.x)
    return np.exp(best[1]), score(best[1])[1]
