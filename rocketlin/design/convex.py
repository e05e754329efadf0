"""Convex multi-slice design with cvxpy: gains (and a command-filter numerator) for many loops.

**Structure linear in the parameters.** With the filters fixed, every design point's loop is
affine in the gain table p (:mod:`rocketlin.design.law`):
L_i(jω; p) = Σ_g v_{i,g}(p)·Φ_{i,g}(jω), where v_i are point i's gains — its own row, or for a
point between slices the schedule's interpolation of its neighbours' rows (linear in p; PCHIP
is linearised about the current table) — and Φ_{i,g} the loop with unit gain g
(e^(−jωτ)F_cmd F_att H_att for kp, …; ka, when a steady-state rule sets it, is affine in kp
and folded in). Several slices, the mid-points and both axes are simply more constraints on
one problem. Optionally the command path's filters F_cmd = N/D are replaced by one filter
with the same denominator D and a free numerator N (N(0) = D(0): unit DC gain), for which L is
affine in N's coefficients with the gains fixed; gain and numerator steps alternate.

**Frequency-domain constraints** on a grid, made convex by linearisation about the current
design L⁰ (Karimi & Kammer-style fixed-structure design; a convex-concave procedure, Yuille &
Rangarajan 2003, Lipp & Boyd 2016):

* *distance from the critical region* — the classical criteria's exclusion region around −1
  is covered by two disks: D₁ (centre −1, radius 2 sin 15° = 0.518: PM ≥ 30° at |L| = 1,
  gain-increase margin ≥ 6.3 dB) and D₂ (centre −1.5, radius 0.5: the gain-reduction segment
  [−2, −1], aero margin ≥ 6 dB). |L − c| ≥ r is concave-violating; since
  |L − c| ≥ Re[(L − c)·conj(u)] for any unit u, the constraint
  Re[(L − c)·conj(L⁰ − c)]/|L⁰ − c| ≥ r is linear and *implies* the original (an inner
  approximation), so every convex iterate keeps the Nyquist curve out of the disks at the grid
  frequencies;
* *gain stabilisation* — |L(jω)| ≤ 10^(−(criterion + margin)/20) over the band of every mode
  currently gain-stabilised: a second-order cone, exact;
* *phase stabilisation* — over the lobe (|L⁰| ≥ 0.9) of every mode currently phase-stabilised,
  L stays on its side of the line through 0 at ±(180° − criterion): a half-plane, exact for
  the chosen side; and its peak stays ≥ +1 dB (linearised, inner);
* the rigid placement bounds of :mod:`rocketlin.design.refine` (ω_n² = μ_c kp − μ_α ≥ ω_min²
  linear; ζ ≤ ζ_max as (μ_c kd/2ζ_max)² ≤ μ_c kp − μ_α, a convex quadratic; ζ ≥ ζ_min with ω_n
  linearised from above, conservative);
* a trust region |p − p⁰| ≤ ρ|p⁰| and non-negative slack variables on the disk and band
  constraints, penalised, so that an infeasible start still has a solution.

**Objective**: while some criterion is violated, the sum of the constraint slacks alone
(feasibility first); then the crossover bandwidth — the sum over slice points of the linearised |L| at
1.05× each point's current rigid crossover (pushing the gain up there moves the crossover up) —
or, for ``objective="margin"``, the smallest disk-distance slack. Each iterate is accepted only
if the surrogate (:mod:`rocketlin.design.surrogate`, closed-loop eigenvalues included) finds
every point stable and the worst slack not worse than before; otherwise ρ shrinks. The caller
verifies the result with the margins engine: the solver's constraints are never trusted alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._frozen import value_object
from ..errors import ModelError
from ..vehicle.model import Criteria, FilterSpec
from ._bands import mode_bands
from .law import DesignLaw, path_responses
from .refine import DesignPoint, RefineResult, placement_slacks
from .sampled import law_axis
from .surrogate import grid_margins
from .tuning import FilterParameters, GainStructure

__all__ = ["ConvexOptions", "convex_refine", "disk_exclusion"]

_D1 = (-1.0, 2.0 * np.sin(np.radians(15.0)))
_D2 = (-1.5, 0.5)
_GAIN_NAMES = ("kp", "kd", "ki", "ka")


def disk_exclusion(phase_margin_deg: float = 30.0, gain_margin_db: float = 6.0):
    """The two disks (centre, radius) covering the classical exclusion region (module docstring)
    for a phase margin (deg, at |L| = 1) and a gain-reduction margin (dB).

    Parameters
    ----------
    phase_margin_deg : float
        Required phase margin at |L| = 1, deg.
    gain_margin_db : float
        Required gain-reduction margin, dB.

    Returns
    -------
    tuple of (float, float)
        The two disks (centre on the real axis of the L-plane, radius), dimensionless.
    """
    r1 = 2.0 * np.sin(np.radians(phase_margin_deg) / 2.0)
    g = 10 ** (gain_margin_db / 20.0)
    return ((-1.0, r1), (-(1.0 + g) / 2.0, (g - 1.0) / 2.0))


@value_object
@dataclass(frozen=True, kw_only=True)
class ConvexOptions:
    """Options of :func:`convex_refine`.

    Attributes
    ----------
    iterations : int
        Convex-concave iterations.
    trust : float
        Initial relative trust region ρ.
    margin_db : float
        Extra dB kept below the gain-stabilisation requirement.
    numerator : bool
        Alternate gain steps with steps on a free command-filter numerator.
    points_per_decade : float
        Density of the constraint grid, number of points per decade.
    penalty : float
        Weight of the constraint slacks in the objective (dimensionless factor).
    """

    iterations: int = 20
    trust: float = 0.3
    margin_db: float = 0.3
    numerator: bool = False
    points_per_decade: float = 25.0
    penalty: float = 100.0


def _affine_gain_map(
    structure: GainStructure, values: np.ndarray, rigid
) -> tuple[np.ndarray, np.ndarray]:
    """(M, a) with [kp, kd, ki, ka] = M·values + a (exact for the affine ka rules)."""
    base = structure.gains(values, rigid)
    g0 = np.array([getattr(base, n) for n in _GAIN_NAMES])
    M = np.zeros((4, structure.size))
    for j in range(structure.size):
        v = values.copy()
        h = 1e-6 * max(abs(v[j]), 1e-3)
        v[j] += h
        gj = structure.gains(v, rigid)
        M[:, j] = (np.array([getattr(gj, n) for n in _GAIN_NAMES]) - g0) / h
    return M, g0 - M @ values


def _blend_jacobian(point: DesignPoint, table: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(B, b) with blend(T) ≈ B·vec(T) + b about ``table`` (exact for linear blends)."""
    t0 = np.asarray(table, dtype=float)
    v0 = np.asarray(point.blend(t0), dtype=float)
    n = t0.size
    B = np.zeros((v0.size, n))
    for idx in point.rows:
        for c in range(t0.shape[1]):
            t = t0.copy()
            h = 1e-6 * max(abs(t[idx, c]), 1e-3)
            t[idx, c] += h
            B[:, idx * t0.shape[1] + c] = (np.asarray(point.blend(t)) - v0) / h
    return B, v0 - B @ t0.ravel()


def _grid(point: DesignPoint, ppd: float) -> np.ndarray:
    ch = point.channels
    w = np.asarray(ch.omega)
    lo = max(0.02, float(w.min()))
    log = np.geomspace(lo, float(w.max()), int(np.log10(w.max() / lo) * ppd) + 1)
    band = [w[(w >= a) & (w <= b)] for _, a, b in mode_bands(ch.modes)]
    return np.unique(np.concatenate([log, *band]))


def _unit_responses(point: DesignPoint, filters, w: np.ndarray, *, command: bool = True):
    """Φ for [kp, kd, ki, ka] at ``w`` and, last, the held drift feedback (coefficient 1:
    kv/s on the accelerometer path plus the navigation row, :mod:`.channels`): shape (5, m),
    delay included."""
    ch = point.channels
    H = ch.channel_response(w)
    nu, law_filters = law_axis(ch, w, filters)  # sampled channels: the law at jν (sampled.py)
    f = path_responses(law_filters, nu, t=ch.t)
    s = 1j * nu
    cmd = f["command"] if command else np.ones_like(s)
    dl = np.exp(-1j * w * ch.delay) * cmd
    held = ch.nav_response(w) + (ch.drift.kv / s * f["accel"] * H[2] if ch.drift.kv else 0.0)
    return np.array(
        [
            dl * f["attitude"] * H[0],
            dl * f["rate"] * H[1],
            dl * f["attitude"] * H[0] / s,
            dl * f["accel"] * H[2],
            dl * held,
        ]
    )


def _command_split(filters: Sequence[FilterSpec]):
    """(numerator, denominator) polynomial coefficients (highest power first) of the product of
    the command-path filters, and the other filters."""
    num, den = np.array([1.0]), np.array([1.0])
    others = []
    for f in filters:
        if f.path != "command":
            others.append(f)
            continue
        p = f.params
        if any(hasattr(v, "keys") for v in p.values()):  # scheduled: no fixed numerator
            return None
        if f.kind == "lowpass2":
            w, z = float(p["omega"]), float(p["zeta"])
            n_, d_ = [w * w], [1.0, 2 * z * w, w * w]
        elif f.kind == "notch":
            w, zn, zd = float(p["omega"]), float(p["zeta_num"]), float(p["zeta_den"])
            n_, d_ = [1.0, 2 * zn * w, w * w], [1.0, 2 * zd * w, w * w]
        elif f.kind == "leadlag":
            wz, wp = float(p["omega_zero"]), float(p["omega_pole"])
            n_, d_ = [wp / wz, wp], [1.0, wp]
        elif f.kind == "tf":
            n_, d_ = list(p["num"]), list(p["den"])
        else:
            return None
        num, den = np.polymul(num, n_), np.polymul(den, d_)
    return num, den, tuple(others)


class _Setup:
    """Per-point frequency data for the convex steps."""

    def __init__(self, points, filters, structure, table, criteria, opts, intents, ppd):
        self.points = points
        self.structure = structure
        self.criteria = criteria
        self.opts = opts
        self.grids = [_grid(p, ppd) for p in points]
        self.intents = intents
        self.refresh(filters, table)

    def refresh(self, filters, table):
        self.filters = tuple(filters)
        self.table = np.asarray(table, dtype=float)
        self.phi = [
            _unit_responses(p, self.filters, w)
            for p, w in zip(self.points, self.grids, strict=True)
        ]
        self.maps = []
        for p in self.points:
            B, b = _blend_jacobian(p, self.table)
            vals = np.asarray(p.blend(self.table))
            M, a = _affine_gain_map(self.structure, vals, p.channels.rigid)
            G = np.vstack([M @ B, np.zeros((1, B.shape[1]))])
            self.maps.append((G, np.append(M @ b + a, 1.0)))  # [kp..ka, held] = G·vec(T) + g

    def loop(self, i: int, vec_table: np.ndarray) -> np.ndarray:
        G, g = self.maps[i]
        return (G @ vec_table + g) @ self.phi[i]


def _gain_step(setup: _Setup, rho: float, objective: str, crossovers, feasibility: bool = False):
    import cvxpy as cp

    T0 = setup.table.ravel()
    n = T0.size
    x = cp.Variable(n)
    cons = [cp.abs(x - T0) <= rho * np.abs(T0), x >= 1e-6]
    penalties = []
    obj_terms = []
    margin_t = cp.Variable()
    crit = setup.criteria
    disks = disk_exclusion(crit.phase_margin_deg, max(crit.aero_gain_margin_db, 0.0))
    for i, p in enumerate(setup.points):
        w = setup.grids[i]
        G, g = setup.maps[i]
        Phi = setup.phi[i]  # (5, m)
        A = (G.T @ Phi).T  # (m, n): L = A @ x + a0
        a0 = g @ Phi
        L0 = A @ T0 + a0
        mag0 = np.abs(L0)
        reach = 1.2 * rho * (np.abs(A) @ np.abs(T0)) + 0.02  # bound on |ΔL| in the trust region
        bands = mode_bands(p.channels.modes)
        in_gain = np.zeros(w.size, bool)
        intents = setup.intents[i]
        for mode, lo, hi in bands:
            sel = (w >= lo) & (w <= hi)
            stab = intents.get(mode.name, "gain" if mag0[sel].max(initial=0) < 1 else "phase")
            req = crit.flex_gain_margin_db if mode.kind == "bending" else crit.slosh_gain_margin_db
            preq = (
                crit.flex_phase_margin_deg
                if mode.kind == "bending"
                else crit.slosh_phase_margin_deg
            )
            if stab == "gain":
                in_gain |= sel
                gmax = 10 ** (-(req + setup.opts.margin_db) / 20.0)
                idx = np.flatnonzero(sel & (mag0 + reach > gmax))
                if idx.size:
                    re, im = A[idx].real, A[idx].imag
                    s_b = cp.Variable(nonneg=True)
                    penalties.append(s_b)
                    cons.append(
                        cp.norm(
                            cp.vstack([re @ x + a0[idx].real, im @ x + a0[idx].imag]), 2, axis=0
                        )
                        <= gmax + s_b
                    )
            else:
                lobe = np.flatnonzero(sel & (mag0 >= 0.9))
                if lobe.size:
                    ang = np.angle(-L0[lobe])
                    side = np.where(ang >= 0, 1.0, -1.0)
                    rot = np.exp(-1j * side * np.radians(preq))
                    # Im(−L·e^{∓jθ})·side ≥ 0
                    M_ = (-(A[lobe]) * rot[:, None]).imag * side[:, None]
                    c_ = (-(a0[lobe]) * rot).imag * side
                    s_p = cp.Variable(nonneg=True)
                    penalties.append(s_p)
                    cons.append(M_ @ x + c_ >= -s_p)
                    k = lobe[np.argmax(mag0[lobe])]
                    u = np.conj(L0[k]) / mag0[k]
                    cons.append((A[k] * u).real @ x + (a0[k] * u).real >= 10 ** (1.0 / 20.0) - s_p)
        for centre, radius in disks:
            dist = np.abs(L0 - centre) - radius
            # constraints the trust region cannot reach are left out
            idx = np.flatnonzero(~in_gain & (mag0 >= 0.2) & (dist < reach))
            if idx.size:
                d0 = L0[idx] - centre
                u = np.conj(d0) / np.abs(d0)
                M_ = (A[idx] * u[:, None]).real
                c_ = ((a0[idx] - centre) * u).real
                s_d = cp.Variable(nonneg=True)
                penalties.append(s_d)
                cons.append(M_ @ x + c_ >= radius - s_d)
                if objective == "margin":
                    cons.append(M_ @ x + c_ - radius >= margin_t)
        if p.kind == "slice" and np.isfinite(crossovers[i]):
            wb = np.array([1.05 * crossovers[i]])
            phib = _unit_responses(p, setup.filters, wb)
            Ab = (G.T @ phib).T[0]
            ab = (g @ phib)[0]
            lb = Ab @ T0 + ab
            u = np.conj(lb) / abs(lb)
            obj_terms.append((Ab * u).real @ x + (ab * u).real)
        # rigid placement bounds (slice points: own row only)
        if p.kind == "slice":
            rp = p.channels.rigid
            Gs = G[:2]
            kp = Gs[0] @ x + g[0]
            kd = Gs[1] @ x + g[1]
            wmin = setup.opts_wmin
            zmin, zmax = setup.zeta_range
            cons.append(rp.mu_c * kp - rp.mu_alpha >= wmin**2)
            cons.append(cp.square(rp.mu_c * kd / (2 * zmax)) <= rp.mu_c * kp - rp.mu_alpha)
            kp0 = Gs[0] @ T0 + g[0]
            wn0 = np.sqrt(max(rp.mu_c * kp0 - rp.mu_alpha, 1e-9))
            wn_lin = wn0 + rp.mu_c * (kp - kp0) / (2 * wn0)
            cons.append(rp.mu_c * kd >= 2 * zmin * wn_lin)
    pen = setup.opts.penalty * cp.sum(cp.hstack(penalties)) if penalties else 0.0
    if feasibility:
        goal = cp.Minimize(pen)
    elif objective == "margin":
        goal = cp.Maximize(margin_t - pen)
    else:
        goal = cp.Maximize((cp.sum(cp.hstack(obj_terms)) if obj_terms else 0.0) - pen)
    prob = cp.Problem(goal, cons)
    try:
        prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return None
    if x.value is None or prob.status not in ("optimal", "optimal_inaccurate"):
        return None
    return np.maximum(np.asarray(x.value, dtype=float), 1e-6).reshape(setup.table.shape)


def convex_refine(
    points: Sequence[DesignPoint],
    filters: FilterParameters,
    structure: GainStructure,
    table0: np.ndarray,
    criteria: Criteria,
    *,
    objective: Literal["bandwidth", "margin"] = "bandwidth",
    reserve: float = 0.02,
    point_reserves: Sequence[float] | None = None,
    min_frequency: float = 0.3,
    zeta_range: tuple[float, float] = (0.3, 2.0),
    options: ConvexOptions | None = None,
) -> RefineResult:
    """Convex-concave refinement of the gain table (module docstring); same interface and result
    as :func:`rocketlin.design.refine.refine` (``filters`` are kept at their base values, or
    replaced by a free-numerator command filter with ``options.numerator``).

    Parameters
    ----------
    points : sequence of DesignPoint
        The design points (slice, axis and channels) the table is refined over.
    filters : FilterParameters
        The filters and their free parameters (kept at their base values unless
        ``options.numerator``).
    structure : GainStructure
        Which gains are free (kp, kd, ki, ka) and how the table rows map to points.
    table0 : ndarray, shape (n_rows, n_free)
        Starting free gains, linear values in their units (kp rad/rad, kd s, ki 1/s, ka rad
        per m/s²).
    criteria : Criteria
        Required margins (dB, deg, s).
    objective : {'bandwidth', 'margin'}
        Maximise the rigid crossover subject to the criteria, or the worst normalised
        margin.
    reserve : float
        Normalised slack (dimensionless) kept at every point.
    point_reserves : sequence of float, optional
        A normalised reserve per point (dimensionless) overriding ``reserve``.
    min_frequency : float
        Floor on the rigid closed-loop natural frequency, rad/s.
    zeta_range : (float, float)
        Bounds on the rigid closed-loop damping ratio (dimensionless).
    options : ConvexOptions, optional
        Iterations, trust region and grid density.

    Returns
    -------
    RefineResult
        The refined table and its surrogate margins.
    """
    opts = options or ConvexOptions()
    table = np.asarray(table0, dtype=float)
    if table.ndim != 2 or table.shape[1] != structure.size or np.any(table <= 0):
        raise ModelError(f"convex_refine: table0 must be (n_rows, {structure.size}) positive gains")
    points = list(points)
    reserves = (
        np.zeros(len(points)) if point_reserves is None else np.asarray(point_reserves, float)
    )
    specs = tuple(filters.base)

    def assess(tab, filt):
        laws, gms = [], []
        for p in points:
            g = structure.gains(np.asarray(p.blend(tab)), p.channels.rigid)
            law = DesignLaw(g, filt)
            gm = grid_margins(p.channels, law, criteria)
            laws.append(law)
            gms.append(gm)
        worst = []
        for p, law, gm, r in zip(points, laws, gms, reserves, strict=True):
            if not gm.stable:
                worst.append(gm.merit)
                continue
            s = min((v.slack for v in gm.verdicts), default=1.0) - reserve - r
            if p.kind == "slice":
                s = min(
                    s,
                    float(
                        placement_slacks(
                            p.channels.rigid, law.gains, min_frequency, zeta_range
                        ).min()
                    ),
                )
            worst.append(s)
        return laws, gms, float(min(worst))

    laws, gms, score = assess(table, specs)
    intents = [{n: st for n, st, _, _ in gm.modes} for gm in gms]
    setup = _Setup(points, specs, structure, table, criteria, opts, intents, opts.points_per_decade)
    setup.opts_wmin = float(min_frequency)
    setup.zeta_range = tuple(zeta_range)
    rho = opts.trust
    its = 0
    for its in range(1, opts.iterations + 1):  # noqa: B007 (its is reported)
        cross = [gm.rigid_crossover for gm in gms]
        new = _gain_step(setup, rho, objective, cross, feasibility=score < 0.0)
        accepted = False
        if new is not None:
            l2, g2, s2 = assess(new, specs)
            if s2 >= min(score, 0.0) - 1e-9 and all(g.stable for g in g2):
                gain = (
                    s2 - score
                    if objective == "margin"
                    else _bandwidth(g2, points) - _bandwidth(gms, points)
                )
                if s2 > score or gain > 0:
                    table, laws, gms, score = new, l2, g2, s2
                    setup.refresh(specs, table)
                    accepted = True
        if opts.numerator and accepted:
            stepped = _numerator_step(points, structure, table, specs, criteria, rho, assess, score)
            if stepped is not None:
                specs, laws, gms, score = stepped
                setup.refresh(specs, table)
        if not accepted:
            rho *= 0.5
            if rho < 1e-3:
                break
    return RefineResult(
        filters=specs,
        table=table,
        laws=tuple(laws),
        margins=tuple(gms),
        worst_slack=score,
        stage1_slack=score,
        evaluations=its,
        message=f"convex-concave: {its} iterations, worst slack {score:.4f}",
    )


def _bandwidth(gms, points) -> float:
    vals = [np.log(g.rigid_crossover) for g, p in zip(gms, points, strict=True)
            if p.kind == "slice" and np.isfinite(g.rigid_crossover) and g.rigid_crossover > 0]  # fmt: skip
    return float(np.mean(vals)) if vals else -np.inf


def _numerator_step(points, structure, table, specs, criteria, rho, assess, score):
    """One convex step on a free numerator of the command filter (fixed denominator)."""
    import cvxpy as cp

    split = _command_split(specs)
    if split is None:
        return None
    num0, den, others = split
    deg = den.size - 1
    if deg < 1:
        return None
    num0 = np.concatenate([np.zeros(deg + 1 - num0.size), num0])
    c = cp.Variable(deg + 1)
    cons = [
        c[deg] == den[-1],
        cp.abs(c - num0) <= rho * np.maximum(np.abs(num0), 1e-3 * np.abs(num0).max()),
    ]
    disks = disk_exclusion(criteria.phase_margin_deg, max(criteria.aero_gain_margin_db, 0.0))
    pen = []
    for p in points:
        w = _grid(p, 30.0)
        g = structure.gains(np.asarray(p.blend(table)), p.channels.rigid)
        phi = _unit_responses(p, others, w, command=False)
        base = g.kp * phi[0] + g.kd * phi[1] + g.ki * phi[2] + g.ka * phi[3] + phi[4]
        s = 1j * law_axis(p.channels, w, ())[0]  # the tf is realised by the plain Tustin map
        powers = np.vstack([s ** (deg - k) for k in range(deg + 1)]).T  # (m, deg+1)
        dval = np.polyval(den, s)
        A = powers * (base / dval)[:, None]
        L0 = A @ num0
        idx = np.flatnonzero(np.abs(L0) >= 0.2)
        for centre, radius in disks:
            d0 = L0[idx] - centre
            u = np.conj(d0) / np.abs(d0)
            sd = cp.Variable(nonneg=True)
            pen.append(sd)
            cons.append((A[idx] * u[:, None]).real @ c - (centre * u).real >= radius - sd)
        for mode, lo, hi in mode_bands(p.channels.modes):
            sel = np.flatnonzero((w >= lo) & (w <= hi))
            if sel.size and np.abs(L0[sel]).max() < 1.0:
                req = (
                    criteria.flex_gain_margin_db
                    if mode.kind == "bending"
                    else criteria.slosh_gain_margin_db
                )
                sb = cp.Variable(nonneg=True)
                pen.append(sb)
                cons.append(cp.norm(cp.vstack([A[sel].real @ c, A[sel].imag @ c]), 2, axis=0)
                            <= 10 ** (-(req + 0.3) / 20.0) + sb)  # fmt: skip
    prob = cp.Problem(cp.Minimize(cp.sum(cp.hstack(pen)) if pen else 0), cons)
    try:
        prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return None
    if c.value is None:
        return None
    tf = FilterSpec(kind="tf", params={"num": tuple(float(v) for v in c.value),
                                       "den": tuple(float(v) for v in den)}, path="command", name="shaping")  # fmt: skip
    new_specs = (*others, tf)
    poles = np.roots(den)
    if np.any(poles.real >= 0):
        return None
    laws, gms, s2 = assess(table, new_specs)
    if s2 > score and all(g.stable for g in gms):
        return new_specs, laws, gms, s2
    return None
