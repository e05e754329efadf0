"""Deterministic worst cases of a margin over a box of structured parameter intervals.

GN&C reviews ask for the worst margin over intervals — mode frequency ±x %, damping in
[ζ_min, ζ_max], sensor slope magnitude and sign, actuator bandwidth, delay — beside the Monte
Carlo statistics. Given a *metric* m(p) (a margin of the loop built at parameter point p; larger
is better) and a box B = Π [lᵢ, uᵢ] × Π {discrete choices}, :func:`worst_case` returns

    m* = min over p ∈ B of m(p)

and the point where it is attained. Every value it reports is the metric at a real point of the
box, so the result is never optimistic with respect to any point it evaluated (in particular the
vertices, the start design and every local search step). The search, per combination of the
discrete choices:

1. **one continuous parameter** (``method="exact-1d"``): a uniform grid of ``grid_points``
   points (ends included) then a bounded Brent minimisation in every grid bracket holding a
   local minimum. The result is the global minimum whenever each dip of m is at least one grid
   spacing wide — the one-parameter modal cases: m(ω_i) has one dip per crossing of a lobe past
   the critical point, whose width in ω_i is set by the mode's damping. The default 65 points
   resolve dips of 1/64 of the interval (3 % of a ±10 % frequency range). Where the metric
   stops applying between two grid points (+inf on one side: a mode's lobe reaches 0 dB and
   the mode becomes phase-stabilised, so its gain margin no longer exists), the edge is found
   by bisection, because the margin's infimum on its side — about 0 dB — lies there;
2. **several continuous parameters** (``method="optimised"``): all 2ᵈ vertices (d ≤ 10), the
   centre and a scrambled Sobol design of ``starts`` points (seeded: the result is
   deterministic), then bounded Nelder–Mead from the best ``local_searches`` points (Gao & Han
   adaptive parameters). A documented optimisation: the value is attained in the box (an upper
   bound of the true worst case) and no worse than the vertex (corner-case) analysis.

An unstable case must carry the worst value (e.g. −inf or 0 for a disk margin α): the metric
decides, the search only minimises.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from .._frozen import frozen_mapping, value_object
from ..errors import AnalysisError
from ._results import ToDict

__all__ = ["ParameterBox", "BoxWorstCase", "worst_case"]

Metric = Callable[[Mapping[str, float]], float]


@value_object
@dataclass(frozen=True)
class ParameterBox(ToDict):
    """A box of continuous intervals and discrete choices.

    Attributes
    ----------
    intervals : Mapping[str, tuple of float]
        Parameter → (low, high), low ≤ high (equal ends fix the parameter), in the parameter's
        own unit (a factor, s, rad/s …).
    choices : Mapping[str, tuple of float]
        Parameter → the finite set of values it can take (e.g. a slope sign (−1, 1)).
    """

    intervals: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    choices: Mapping[str, tuple[float, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        iv = {}
        for name, bounds in dict(self.intervals).items():
            try:
                lo, hi = (float(b) for b in bounds)
            except (TypeError, ValueError):
                raise AnalysisError(
                    f"ParameterBox: interval {name!r} must be (low, high); got {bounds!r}"
                ) from None
            if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
                raise AnalysisError(
                    f"ParameterBox: interval {name!r} needs finite low ≤ high; got [{lo}, {hi}]"
                )
            iv[str(name)] = (lo, hi)
        ch = {}
        for name, values in dict(self.choices).items():
            vals = tuple(float(v) for v in np.atleast_1d(np.asarray(values, dtype=float)))
            if not vals or not all(np.isfinite(vals)):
                raise AnalysisError(
                    f"ParameterBox: choice {name!r} needs finite values; got {values!r}"
                )
            if name in iv:
                raise AnalysisError(f"ParameterBox: {name!r} is both an interval and a choice")
            ch[str(name)] = tuple(dict.fromkeys(vals))
        object.__setattr__(self, "intervals", frozen_mapping(iv))
        object.__setattr__(self, "choices", frozen_mapping(ch))

    @property
    def names(self) -> tuple[str, ...]:
        """Interval names, then choice names."""
        return tuple(self.intervals) + tuple(self.choices)

    @property
    def lower(self) -> np.ndarray:
        """Lower ends of the intervals, shape (d,)."""
        return np.array([v[0] for v in self.intervals.values()], dtype=float)

    @property
    def upper(self) -> np.ndarray:
        """Upper ends of the intervals, shape (d,)."""
        return np.array([v[1] for v in self.intervals.values()], dtype=float)

    def contains(self, point: Mapping[str, float], *, rtol: float = 1e-12) -> bool:
        """True when ``point`` lies in the box (intervals within ``rtol`` of their width)."""
        for name, (lo, hi) in self.intervals.items():
            tol = rtol * max(hi - lo, abs(lo), abs(hi), 1e-300)
            if not lo - tol <= float(point[name]) <= hi + tol:
                return False
        return all(float(point[n]) in vals for n, vals in self.choices.items())

    def sample(self, n: int, *, seed: int = 0) -> tuple[dict[str, float], ...]:
        """``n`` points drawn uniformly in the box (choices with equal weights), seeded."""
        rng = np.random.default_rng(seed)
        lo, hi = self.lower, self.upper
        u = rng.uniform(size=(n, lo.size))
        cont = lo + u * (hi - lo)
        out = []
        for k in range(n):
            p = {name: float(cont[k, j]) for j, name in enumerate(self.intervals)}
            for name, vals in self.choices.items():
                p[name] = float(vals[rng.integers(len(vals))])
            out.append(p)
        return tuple(out)


@value_object
@dataclass(frozen=True)
class BoxWorstCase(ToDict):
    """The worst value of a metric over a box.

    Attributes
    ----------
    value : float
        min of the metric over the evaluated points (attained at ``point``); in the units of the metric (dB, deg or s).
    point : Mapping[str, float]
        Where.
    vertex_value : float
        The worst vertex (corner-case analysis: all interval ends × all choices); nan when (in the units of the metric (dB, deg or s))
        the vertices were not enumerated (more than 10 intervals).
    vertex_point : Mapping[str, float] or None
    evaluations : int
        Metric evaluations.
    method : {"exact-1d", "optimised", "vertices"}
        Search used (module docstring); "vertices" when no interval has a width.
    """

    value: float
    point: Mapping[str, float]
    vertex_value: float
    vertex_point: Mapping[str, float] | None
    evaluations: int
    method: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", frozen_mapping(dict(self.point)))
        if self.vertex_point is not None:
            object.__setattr__(self, "vertex_point", frozen_mapping(dict(self.vertex_point)))


class _Counter:
    def __init__(self, metric: Metric, names_c: Sequence[str], fixed: Mapping[str, float]):
        self.metric, self.names, self.fixed = metric, tuple(names_c), dict(fixed)
        self.n = 0
        self.best = (np.inf, None)

    def __call__(self, x) -> float:
        p = dict(self.fixed)
        p.update({n: float(v) for n, v in zip(self.names, np.atleast_1d(x), strict=True)})
        try:
            val = float(self.metric(p))
        except AnalysisError:
            raise
        self.n += 1
        if np.isnan(val):
            raise AnalysisError(f"worst_case: the metric returned nan at {p}")
        if val < self.best[0] or self.best[1] is None:
            self.best = (val, p)
        return val


def worst_case(
    metric: Metric,
    box: ParameterBox,
    *,
    grid_points: int = 65,
    starts: int = 32,
    local_searches: int = 3,
    seed: int = 0,
    xatol: float = 1e-6,
) -> BoxWorstCase:
    """min over ``box`` of ``metric`` (module docstring).

    Parameters
    ----------
    metric : callable
        ``metric(point) -> float`` with ``point`` a {name: value} mapping over ``box.names``;
        larger is better, unstable cases should return the worst value (−inf).
    box : ParameterBox
    grid_points : int
        Grid of the one-parameter search (≥ 3).
    starts : int
        Sobol start points of the several-parameter search.
    local_searches : int
        Local searches from the best start points.
    seed : int
        Seed of the Sobol scrambling.
    xatol : float
        Tolerance of the local searches, as a fraction of each interval's width.

    Returns
    -------
    BoxWorstCase
    """
    if not isinstance(box, ParameterBox):
        raise AnalysisError(f"worst_case: box must be a ParameterBox; got {type(box).__name__}")
    if grid_points < 3:
        raise AnalysisError(f"worst_case: grid_points must be ≥ 3; got {grid_points}")
    names = tuple(box.intervals)
    lo, hi = box.lower, box.upper
    free = [j for j in range(len(names)) if hi[j] > lo[j]]
    fixed_iv = {names[j]: lo[j] for j in range(len(names)) if j not in free}
    free_names = [names[j] for j in free]
    lo_f, hi_f = lo[free], hi[free]
    combos = [
        dict(zip(box.choices, c, strict=True)) for c in itertools.product(*box.choices.values())
    ]
    total = 0
    best_val, best_pt = np.inf, None
    v_best, v_pt = np.inf, None
    method = "vertices" if not free else ("exact-1d" if len(free) == 1 else "optimised")
    for combo in combos:
        f = _Counter(metric, free_names, {**fixed_iv, **combo})
        # vertices (corner cases)
        if len(free) <= 10:
            for corner in itertools.product(*zip(lo_f, hi_f, strict=True)):
                val = f(np.array(corner))
                if val < v_best:
                    v_best, v_pt = val, dict(f.fixed, **dict(zip(free_names, corner, strict=True)))
        if len(free) == 1:
            _search_1d(f, lo_f[0], hi_f[0], grid_points, xatol)
        elif free:
            _search_nd(f, lo_f, hi_f, starts, local_searches, seed, xatol)
        total += f.n
        if f.best[0] < best_val or best_pt is None:
            best_val, best_pt = f.best
    if len(free) > 10:
        v_best, v_pt = np.nan, None
    return BoxWorstCase(
        value=float(best_val),
        point=best_pt,
        vertex_value=float(v_best),
        vertex_point=v_pt,
        evaluations=int(total),
        method=method,
    )


def _search_1d(f: _Counter, lo: float, hi: float, n: int, xatol: float) -> None:
    x = np.linspace(lo, hi, n)
    v = np.array([f(np.array([xi])) for xi in x])
    finite = np.where(np.isfinite(v), v, -np.inf)
    for i in range(1, n - 1):
        if finite[i] <= finite[i - 1] and finite[i] <= finite[i + 1] and np.isfinite(v[i]):
            minimize_scalar(
                lambda t: f(np.array([t])),
                bounds=(x[i - 1], x[i + 1]),
                method="bounded",
                options={"xatol": xatol * (hi - lo)},
            )
    for i in range(n - 1):
        if np.isfinite(v[i]) != np.isfinite(v[i + 1]) and np.inf in (v[i], v[i + 1]):
            _bisect_to_edge(f, x[i], x[i + 1], v[i], xatol * (hi - lo))


def _bisect_to_edge(f: _Counter, a: float, b: float, fa: float, tol: float) -> None:
    """The metric stops applying between ``a`` and ``b`` (+inf on one side: a mode's lobe
    reaches 0 dB and it becomes phase-stabilised, so it has no gain margin there): its
    infimum on the finite side may lie at that edge, which no grid point or bracketed
    minimisation reaches. Bisect to the edge, to ``tol``, evaluating the metric (so the last
    finite point is a real case of the box)."""
    x_fin, x_na = (a, b) if np.isfinite(fa) else (b, a)
    while abs(x_na - x_fin) > tol:
        m = 0.5 * (x_fin + x_na)
        if np.isfinite(f(np.array([m]))):
            x_fin = m
        else:
            x_na = m


def _search_nd(f: _Counter, lo, hi, starts: int, k: int, seed: int, xatol: float) -> None:
    d = lo.size
    m = int(2 ** np.ceil(np.log2(max(starts, 2))))
    from scipy.stats import qmc  # scipy.stats costs ~1 s to import: only where it is used

    u = qmc.Sobol(d, scramble=True, seed=seed).random(m)
    pts = np.vstack([0.5 * (lo + hi), lo + u * (hi - lo)])
    vals = np.array([f(p) for p in pts])
    order = np.argsort(np.where(np.isfinite(vals), vals, -np.inf))
    # local searches also from the best vertex, which the corner analysis found
    seeds = [pts[i] for i in order[:k]]
    if f.best[1] is not None:
        seeds.append(np.array([f.best[1][n] for n in f.names]))
    scale = hi - lo
    for x0 in seeds:
        minimize(
            lambda z: f(lo + z * scale),
            (x0 - lo) / scale,
            method="Nelder-Mead",
            bounds=[(0.0, 1.0)] * d,
            options={"xatol": xatol, "fatol": 0.0, "maxfev": 200 * d, "adaptive": True},
        )
