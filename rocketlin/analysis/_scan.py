"""Frequency scans that bracket every crossing and count Nyquist encirclements.

Two scans share one result type:

* :func:`certified_scan` (modal path). On an interval I = [a, b] of the frequency axis, with
  midpoint m and half-width h, the residue form G(x) = d + Σ rᵢ/(x − λᵢ) gives, with
  δᵢ = distance from λᵢ to the image of I (the segment jI, or the arc e^{jIΔt}),

      |G| ≤ |d| + Σ|rᵢ|/δᵢ,  |dG/dω| ≤ Σ|rᵢ|/δᵢ²,  |d²G/dω²| ≤ 2Σ|rᵢ|/δᵢ³     (continuous;
      discrete: ×Δt and Δt²(Σ|rᵢ|/δᵢ² + 2Σ|rᵢ|/δᵢ³)), and the delay factor adds τ-terms.

  Hence every L(jω), ω ∈ I, lies in the disk of radius ρ = h·max|L'| around L(jm) (plus an
  evaluation-error allowance). An interval is *resolved* for

  - gain crossings when the disk misses the unit circle, or when |L|² is provably monotone on I
    (|d|L|²/dω| at m exceeds h·max|d²|L|²/dω²|), so that a crossing exists iff the end values
    straddle 1, and then it is unique;
  - phase crossings when the disk misses the ray (−∞, 0] (or lies inside |L| < floor), or when
    Im L is provably monotone, so that a zero of Im L exists iff the end values have opposite
    signs, and is unique;
  - the Nyquist count when ρ < 0.9|1 + L(jm)|: the arc of 1 + L over I then stays in a disk
    that excludes 0, so its argument change is the principal value of arg(F(b)/F(a)).

  Unresolved intervals are halved. This is a proof (up to the stated floating-point allowance)
  that the brackets found contain every crossing of the residue form, however narrow: no grid
  density has to be guessed. Above the pole radius R = max|λᵢ| the Markov expansion
  G − d = Σₖ c Aᵏ b / s^{k+1} gives much tighter bounds (it keeps the cancellation between
  residues), used both on intervals and for the tail beyond ω_max.

* :func:`sampled_scan` (Schur path: defective A). No residue bounds exist, so it samples a dense
  pole-aware grid, brackets sign changes, and — because two crossings inside one grid interval
  give no sign change — checks every local minimum of |log|L|| and of |sin ∠L| near 0 that lies
  within the cluster band of a lightly damped pole by a bounded scalar minimisation between the
  neighbouring grid points (a lobe that pokes through 0 dB or −180° between grid points has such
  an extremum). Nyquist phase steps are bisected until below π/4. It is marked not certified.

Both scans exclude tiny gaps around poles on the stability boundary (infinite gain) and close
them with small indentations to the stable side for the Nyquist count.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from .grid import frequency_grid
from .response import PreparedLoop

_EVAL_TOL = 1e-11  # relative evaluation-error allowance of the residue sum
_MIN_REL_WIDTH = 1e-13  # intervals narrower than this (relative) are reported unresolved
_MAX_LEVELS = 80
_CHUNK = 2_000_000
_TAIL_EXTENSIONS = 12
_MAX_INTERVALS = 100_000  # live intervals per refinement level


@dataclass(frozen=True)
class Scan:
    """Result of a scan (private): brackets, samples and the half-contour argument change."""

    omega: np.ndarray  # sorted sample frequencies, rad/s
    values: np.ndarray  # L at omega
    gain_brackets: np.ndarray  # (k, 2)
    phase_brackets: np.ndarray  # (k, 2)
    winding_half: float  # arg change of 1 + L over the upper half contour, rad
    gaps: tuple[tuple[float, float], ...]  # excluded intervals around boundary poles
    omega_max: float
    certified: bool
    unresolved: tuple[tuple[float, float], ...]
    notes: tuple[str, ...]
    nyquist_resolved: bool = True  # no interval's share of the Nyquist winding is in doubt
    proven: bool = False  # True for the certified scan (bounds), False for the sampled one
    # final partition of the certified scan: a, b, L(m), bound on |dL/dω|, disk radius ρ
    cells: tuple[np.ndarray, ...] | None = None


# --------------------------------------------------------------------- shared geometry
def _default_omega_max(pl: PreparedLoop) -> float:
    if pl.dt is not None:
        return pl.nyquist_frequency
    mag = np.abs(pl.poles)
    return max(10.0, 10.0 * float(mag.max(initial=0.0)))


def _segments(pl: PreparedLoop, omega_max: float, radius_fn):
    """Intervals of the frequency axis between boundary poles, and the indentation arcs.

    Returns (segments, arcs): segments is a list of (lo, hi); arcs is a list of
    (omega_p, eps, part) with part in {'start', 'full', 'end'}.
    """
    wp = pl.axis_pole_frequencies
    top = pl.nyquist_frequency if pl.dt is not None else omega_max
    lo = 0.0
    segments, arcs, gaps = [], [], []
    for w in wp:
        eps = radius_fn(w)
        if w <= 1e-300 or w < eps:
            arcs.append((0.0, eps, "start"))
            lo = eps
            gaps.append((0.0, eps))
            continue
        if pl.dt is not None and w >= top * (1 - 1e-12):
            segments.append((lo, top - eps))
            arcs.append((top, eps, "end"))
            gaps.append((top - eps, top))
            return segments, arcs, gaps
        segments.append((lo, w - eps))
        arcs.append((w, eps, "full"))
        gaps.append((w - eps, w + eps))
        lo = w + eps
    segments.append((lo, top))
    return segments, arcs, gaps


def _arc_winding(pl: PreparedLoop, w: float, eps: float, part: str) -> float:
    """Argument change of 1 + L along the indentation around the boundary pole at ω = w."""
    if part == "start":
        phi0, phi1 = 0.0, np.pi / 2
    elif part == "end":
        phi0, phi1 = -np.pi / 2, 0.0
    else:
        phi0, phi1 = -np.pi / 2, np.pi / 2
    for count in (65, 257, 1025, 4097):
        phi = np.linspace(phi0, phi1, count)
        if pl.dt is None:
            x = 1j * w + eps * np.exp(1j * phi)
            ends = []
        else:
            zp = np.exp(1j * w * pl.dt)
            x = zp + eps * pl.dt * zp * np.exp(1j * phi)
            ends = [np.exp(1j * (w - eps) * pl.dt), np.exp(1j * (w + eps) * pl.dt)]
            if part == "start":
                x = np.concatenate([x, ends[1:]])
            elif part == "end":
                x = np.concatenate([ends[:1], x])
            else:
                x = np.concatenate([ends[:1], x, ends[1:]])
        f = 1.0 + pl.evaluate(x)
        steps = np.angle(f[1:] / f[:-1])
        if np.max(np.abs(steps), initial=0.0) < np.pi / 3:
            return float(np.sum(steps))
    return float(np.sum(steps))


# --------------------------------------------------------------------- certified scan
def _distances(pl: PreparedLoop, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each pole to the image of each interval [a, b]; shape (k, n)."""
    lam = pl.poles
    if pl.dt is None:
        y = np.clip(lam.imag[None, :], a[:, None], b[:, None])
        return np.hypot(lam.real[None, :], lam.imag[None, :] - y)
    ta, tb = a[:, None] * pl.dt, b[:, None] * pl.dt
    ang = np.angle(lam)[None, :]
    inside = (ang >= ta) & (ang <= tb)
    da = np.abs(lam[None, :] - np.exp(1j * ta))
    db = np.abs(lam[None, :] - np.exp(1j * tb))
    return np.where(inside, np.abs(np.abs(lam) - 1.0)[None, :], np.minimum(da, db))


_MARKOV_TERMS = 8


def markov_data(pl: PreparedLoop, absr: np.ndarray):
    """|Markov parameters| |c Aᵏ b| (k < K), the pole radius R and Σ|rᵢ| for high-ω bounds."""
    if pl.dt is not None or pl.nstates == 0:
        return None
    keep = absr > 0
    radius = float(np.max(np.abs(pl.poles[keep]), initial=0.0))
    A, x = np.asarray(pl.A), np.asarray(pl.b, dtype=float)
    out = []
    for _ in range(_MARKOV_TERMS):
        out.append(abs(float(np.asarray(pl.c) @ x)))
        x = A @ x
    return np.array(out), radius, float(absr.sum())


def markov_bounds(mk, a: np.ndarray):
    """Bounds on |G − d|, |G'|, |G''| for |s| ≥ a > R from G − d = Σₖ mₖ s^{−k−1} (else inf).

    With the Markov parameters mₖ = c Aᵏ b = Σᵢ rᵢλᵢᵏ, the remainder after K terms is
    Σᵢ rᵢ (λᵢ/s)^K / (s − λᵢ), bounded by Σ|rᵢ| R^K / (|s|^K (|s| − R)); its derivatives alike.
    These bounds keep the cancellation between residues that the term-by-term bound loses.
    """
    m, R, S = mk
    K = m.size
    x = np.asarray(a, dtype=float)
    ok = x > 1.05 * R
    x = np.where(ok, x, 2.0 * R + 1.0)
    k = np.arange(K)[None, :]
    p = m[None, :] / x[:, None] ** (k + 1)
    e = x - R
    q = S * (R / x) ** K
    b0 = p.sum(1) + q / e
    b1 = (p * (k + 1)).sum(1) / x + q * (K / (x * e) + 1.0 / e**2)
    b2 = (p * (k + 1) * (k + 2)).sum(1) / x**2 + q * (
        K * (K + 1) / (x**2 * e) + 2 * K / (x * e**2) + 2.0 / e**3
    )
    inf = np.full(x.shape, np.inf)
    return np.where(ok, b0, inf), np.where(ok, b1, inf), np.where(ok, b2, inf)


def interval_bounds(pl: PreparedLoop, a: np.ndarray, b: np.ndarray, absr: np.ndarray, mk=None):
    """Bounds (M0, M1, M2) on |L|, |dL/dω|, |d²L/dω²| over each interval (modal path), plus the
    term-by-term sums Σ|rᵢ|/δᵢ and its ω-derivative bound used for error allowances."""
    k = a.size
    s1, s2, s3 = np.empty(k), np.empty(k), np.empty(k)
    n = max(pl.nstates, 1)
    step = max(1, _CHUNK // n)
    for lo in range(0, k, step):
        sl = slice(lo, lo + step)
        with np.errstate(divide="ignore"):
            inv = 1.0 / _distances(pl, a[sl], b[sl])
        s1[sl] = inv @ absr
        inv2 = inv * inv
        s2[sl] = inv2 @ absr
        s3[sl] = (inv2 * inv) @ absr
    tau = pl.delay
    m0 = abs(pl.d) + s1
    if pl.dt is None:
        g1, g2 = s2, 2.0 * s3
        if mk is not None:
            b0, b1, b2 = markov_bounds(mk, a)
            m0 = np.minimum(m0, abs(pl.d) + b0)
            g1, g2 = np.minimum(g1, b1), np.minimum(g2, b2)
    else:
        g1, g2 = pl.dt * s2, pl.dt**2 * (s2 + 2.0 * s3)
    m1 = g1 + tau * m0
    m2 = g2 + 2.0 * tau * g1 + tau**2 * m0
    return m0, m1, m2, s1, g1


def _scan_residues(pl: PreparedLoop) -> np.ndarray:
    absr = np.abs(pl.residues)
    axis = pl._axis_mask()
    tiny = absr <= 1e-14 * max(float(absr.sum()), 1e-300)
    return np.where(axis & tiny, 0.0, absr)


def _modal_radius(pl: PreparedLoop, absr: np.ndarray, omega_max: float):
    mag = np.abs(pl.s_poles)
    ref = float(mag[mag > 0].min()) if np.any(mag > 0) else 1.0
    ref = min(ref, omega_max * 1e-3)

    def radius(w: float) -> float:
        eps = 1e-6 * max(w, ref)
        for _ in range(8):
            lo, hi = np.array([max(w - eps, 0.0)]), np.array([w + eps])
            d = _distances(pl, lo, hi)[0]
            near = d <= 1.5 * eps * (pl.dt or 1.0)
            with np.errstate(divide="ignore"):
                rest = abs(pl.d) + float(np.sum(np.where(near, 0.0, absr / d)))
            rp = float(np.sum(np.where(near, absr, 0.0)))
            if rp == 0.0 or rp / (eps * (pl.dt or 1.0)) >= 2.0 * (1.0 + rest):
                return eps
            eps *= 0.1
        return eps

    return radius


def certified_scan(
    pl: PreparedLoop,
    *,
    initial: np.ndarray | None = None,
    omega_max: float | None = None,
    floor: float = 1e-4,
    nyquist: bool = True,
) -> Scan:
    """Certified bracketing on the modal path (module docstring). floor: |L| below which phase
    crossovers are not sought (their gain margin exceeds −20·log10(floor) dB)."""
    absr = _scan_residues(pl)
    mk = markov_data(pl, absr)
    notes: list[str] = []
    wmax = _default_omega_max(pl) if omega_max is None else float(omega_max)
    tail_ok, tail_nyq, wmax, tail_winding = (True, True, wmax, 0.0)
    if pl.dt is None:
        tail_ok, tail_nyq, wmax, tail_winding, tail_note = _tail(pl, absr, mk, wmax, floor, nyquist)
        if tail_note:
            notes.append(tail_note)
    radius = _modal_radius(pl, absr, wmax)
    segments, arcs, gaps = _segments(pl, wmax, radius)
    init = frequency_grid(pl, omega_max=wmax, points_per_decade=10, cluster_offsets=(0, 3))
    if initial is not None:
        init = np.union1d(init, np.asarray(initial, dtype=float))
    edges = []
    for lo, hi in segments:
        if hi <= lo:
            continue
        inner = init[(init > lo) & (init < hi)]
        e = np.concatenate([[lo], inner, [hi]])
        edges.append(e)
    a = np.concatenate([e[:-1] for e in edges]) if edges else np.zeros(0)
    b = np.concatenate([e[1:] for e in edges]) if edges else np.zeros(0)
    pts = np.unique(np.concatenate([a, b])) if a.size else np.zeros(0)
    lp = _real_at_symmetry_points(pl, pts, pl.response(pts))
    la = lp[np.searchsorted(pts, a)]
    lb = lp[np.searchsorted(pts, b)]
    pend = np.ones((3, a.size), dtype=bool)
    pend[2] &= nyquist
    samples_w, samples_l = [pts], [lp]
    gain_br, phase_br, unresolved, cells = [], [], [], []
    nyq_ok = True
    winding = 0.0
    tol = max(_EVAL_TOL, 100.0 * pl.representation_error)
    for _level in range(_MAX_LEVELS):
        if a.size == 0:
            break
        m = 0.5 * (a + b)
        h = 0.5 * (b - a)
        lm, dlm = pl.response_derivative(m)
        m0, m1, m2, s1, g1 = interval_bounds(pl, a, b, absr, mk)
        eps_v = tol * (abs(pl.d) + s1)
        eps_d = tol * g1 + pl.delay * eps_v
        rho = m1 * h * (1 + 1e-9) + eps_v
        mag = np.abs(lm)
        lmax = np.minimum(mag + rho, m0)
        # gain: |L| = 1
        g_away = np.abs(mag - 1.0) > rho
        dg = 2.0 * np.real(np.conj(lm) * dlm)
        g_mono = np.abs(dg) > h * 2.0 * (m1**2 + lmax * m2) * (1 + 1e-9) + 2 * (
            eps_v * np.abs(dlm) + lmax * eps_d
        )
        g_res = g_away | g_mono
        # phase: L on (−∞, 0]
        ray = np.where(lm.real <= 0, np.abs(lm.imag), mag)
        p_away = (ray > rho) | (lmax < floor)
        p_mono = np.abs(dlm.imag) > h * m2 * (1 + 1e-9) + eps_d
        p_res = p_away | p_mono
        # Nyquist: 1 + L keeps away from 0
        n_res = rho < 0.9 * np.abs(1.0 + lm)
        newly = np.stack([pend[0] & g_res, pend[1] & p_res, pend[2] & n_res])
        sel = newly[0] & ~g_away
        gl, gr = np.abs(la[sel]) - 1.0, np.abs(lb[sel]) - 1.0
        straddle = (gl < 0) != (gr < 0)
        gain_br.append(np.stack([a[sel][straddle], b[sel][straddle]], axis=1))
        sel = newly[1] & ~p_away
        pl_, pr_ = la[sel].imag, lb[sel].imag
        straddle = ((pl_ < 0) & (pr_ > 0)) | ((pl_ > 0) & (pr_ < 0))
        phase_br.append(np.stack([a[sel][straddle], b[sel][straddle]], axis=1))
        sel = newly[2]
        winding += float(np.sum(np.angle((1.0 + lb[sel]) / (1.0 + la[sel]))))
        pend &= ~newly
        split = pend.any(axis=0)
        done = ~split
        cells.append((a[done], b[done], lm[done], m1[done], rho[done]))
        samples_w.append(m[split])
        samples_l.append(lm[split])
        tiny = split & (h <= _MIN_REL_WIDTH * np.maximum(m, 1e-300))
        if 2 * int(np.sum(split)) > _MAX_INTERVALS:  # degenerate loop (e.g. L real on the axis)
            tiny = split
            notes.append(f"interval budget {_MAX_INTERVALS} exhausted at refinement level {_level}")
        unresolved.extend(zip(a[tiny].tolist(), b[tiny].tolist(), strict=True))
        nyq_ok &= not np.any(pend[2] & tiny)
        split &= ~tiny
        idx = np.flatnonzero(split)
        a = np.concatenate([a[idx], m[idx]])
        b = np.concatenate([m[idx], b[idx]])
        la, lb = np.concatenate([la[idx], lm[idx]]), np.concatenate([lm[idx], lb[idx]])
        pend = np.concatenate([pend[:, idx], pend[:, idx]], axis=1)
    else:
        unresolved.extend(zip(a.tolist(), b.tolist(), strict=True))
        nyq_ok &= not np.any(pend[2])
    unresolved = _merge(unresolved)
    for w, eps, part in arcs:
        winding += _arc_winding(pl, w, eps, part)
    winding += tail_winding
    w_all = np.concatenate(samples_w)
    l_all = np.concatenate(samples_l)
    order = np.argsort(w_all, kind="stable")
    w_all, l_all = w_all[order], l_all[order]
    keep = np.concatenate([[True], np.diff(w_all) > 0]) if w_all.size else np.zeros(0, bool)
    if unresolved:
        notes.append(
            f"{len(unresolved)} frequency range(s) not resolved (a tangency, L real on a whole"
            " interval, or a root of 1 + L on the axis)"
        )
    return Scan(
        omega=w_all[keep],
        values=l_all[keep],
        gain_brackets=_stack(gain_br),
        phase_brackets=_stack(phase_br),
        winding_half=winding if nyquist else np.nan,
        gaps=tuple(gaps),
        omega_max=wmax,
        certified=tail_ok and not unresolved,
        unresolved=tuple(unresolved),
        notes=tuple(notes),
        nyquist_resolved=bool(nyq_ok and tail_nyq),
        proven=True,
        cells=tuple(np.concatenate([c[k] for c in cells]) for k in range(5)) if cells else None,
    )


def _real_at_symmetry_points(pl: PreparedLoop, w: np.ndarray, lw: np.ndarray) -> np.ndarray:
    """L is real at ω = 0 (and at π/Δt for discrete loops): drop the rounding-level Im part."""
    lw = lw.copy()
    sym = w == 0
    if pl.dt is not None:
        sym |= w == pl.nyquist_frequency
    lw[sym] = lw[sym].real
    return lw


def _tail(pl: PreparedLoop, absr: np.ndarray, mk, wmax: float, floor: float, nyquist: bool):
    """Extend ω_max until the tail bound proves there is nothing left beyond it."""
    d = abs(pl.d)
    mag = np.abs(pl.poles)
    top = float(mag.max(initial=0.0))
    wmax = max(wmax, 2.0 * top)
    for _ in range(_TAIL_EXTENSIONS):
        t = float(np.sum(absr / (wmax - mag))) if mag.size else 0.0
        if mk is not None:
            t = min(t, float(markov_bounds(mk, np.array([wmax]))[0][0]))
        gain_ok = abs(d - 1.0) > t
        phase_ok = d + t < floor
        if pl.delay:
            nyq_ok = d + t < 0.9
        else:
            nyq_ok = t < 0.9 * abs(1.0 + pl.d)
        if gain_ok and nyq_ok and (phase_ok or d >= floor):
            break
        wmax *= 10.0
    note = ""
    if not (gain_ok and nyq_ok):
        note = f"tail beyond {wmax:.3g} rad/s not proven free of crossings"
    elif not phase_ok:
        note = f"phase crossovers above {wmax:.3g} rad/s (where L ≈ D = {pl.d:.3g}) are not sought"
    winding = 0.0
    if nyquist:
        f_top = 1.0 + pl.response(np.array([wmax]))[0]
        f_end = 1.0 if pl.delay else 1.0 + pl.d
        winding = float(np.angle(f_end / f_top))
    return gain_ok and nyq_ok, nyq_ok, wmax, winding, note


def _merge(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for lo, hi in sorted(intervals):
        if out and lo <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def _stack(parts: list[np.ndarray]) -> np.ndarray:
    parts = [p for p in parts if p.size]
    if not parts:
        return np.zeros((0, 2))
    out = np.concatenate(parts, axis=0)
    return out[np.argsort(out[:, 0])]


# --------------------------------------------------------------------- sampled scan
def sampled_scan(
    pl: PreparedLoop,
    *,
    initial: np.ndarray | None = None,
    omega_max: float | None = None,
    floor: float = 1e-4,
    nyquist: bool = True,
    points_per_decade: float = 200.0,
) -> Scan:
    """Dense pole-aware sampling with sign-change and extremum tests (module docstring)."""
    notes = [
        "sampled scan (Schur path): crossings bracketed on a dense pole-aware grid, not proven"
    ]
    wmax = _default_omega_max(pl) if omega_max is None else float(omega_max)
    if pl.dt is None:
        for _ in range(_TAIL_EXTENSIONS):
            lw = np.abs(pl.response(np.array([wmax, 10 * wmax])))
            if np.all(np.abs(lw - 1.0) > 0.1) and np.all(
                np.abs(pl.response(np.array([wmax]))[0] - pl.d) < 0.1 * abs(1 + pl.d)
            ):
                break
            wmax *= 10.0
    ref = np.abs(pl.s_poles)
    ref = float(ref[ref > 0].min()) if np.any(ref > 0) else 1.0

    def radius(w: float) -> float:
        return 1e-6 * max(w, min(ref, wmax * 1e-3))

    segments, arcs, gaps = _segments(pl, wmax, radius)
    offsets = (0, 0.1, 0.2, 0.35, 0.5, 0.75, 1, 1.5, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64)
    grid = frequency_grid(
        pl, omega_max=wmax, points_per_decade=points_per_decade, cluster_offsets=offsets
    )
    if initial is not None:
        grid = np.union1d(grid, np.asarray(initial, dtype=float))
    ws, ls, gain_br, phase_br = [], [], [], []
    winding = 0.0
    band = _cluster_bands(pl)
    for lo, hi in segments:
        if hi <= lo:
            continue
        w = np.concatenate([[lo], grid[(grid > lo) & (grid < hi)], [hi]])
        w, lw = _refine_phase_steps(pl, w, _real_at_symmetry_points(pl, w, pl.response(w)))
        ws.append(w)
        ls.append(lw)
        winding += float(np.sum(np.angle((1.0 + lw[1:]) / (1.0 + lw[:-1]))))
        gain_f = np.log(np.maximum(np.abs(lw), 1e-300))
        gain_br.append(_brackets(w, gain_f, band, lambda x: np.log(np.abs(pl.response(x)))))
        mag = np.maximum(np.abs(lw), 1e-300)
        phase_f = lw.imag / mag

        def sin_arg(x):
            v = pl.response(x)
            return v.imag / np.maximum(np.abs(v), 1e-300)

        keep = (lw.real < 0) & (mag >= floor)
        phase_br.append(_brackets(w, phase_f, band, sin_arg, candidate=keep, strict=True))
    for w, eps, part in arcs:
        winding += _arc_winding(pl, w, eps, part)
    if pl.dt is None and nyquist:
        f_top = 1.0 + pl.response(np.array([wmax]))[0]
        winding += float(np.angle((1.0 if pl.delay else 1.0 + pl.d) / f_top))
    w_all = np.concatenate(ws) if ws else np.zeros(0)
    l_all = np.concatenate(ls) if ls else np.zeros(0, complex)
    order = np.argsort(w_all, kind="stable")
    return Scan(
        omega=w_all[order],
        values=l_all[order],
        gain_brackets=_stack(gain_br),
        phase_brackets=_stack(phase_br),
        winding_half=winding if nyquist else np.nan,
        gaps=tuple(gaps),
        omega_max=wmax,
        certified=False,
        unresolved=(),
        notes=tuple(notes),
    )


def _cluster_bands(pl: PreparedLoop) -> np.ndarray:
    """(k, 2) frequency bands ω_n(1 ± 64ζ) around lightly damped poles."""
    p = pl.s_poles
    p = p[(p.imag > 0) & (np.abs(p) > 0)]
    z = -p.real / np.abs(p)
    p, z = p[z < 0.3], np.maximum(z[z < 0.3], 1e-9)
    wn = np.abs(p)
    return np.stack([wn * (1 - 64 * z), wn * (1 + 64 * z)], axis=1) if p.size else np.zeros((0, 2))


def _refine_phase_steps(pl: PreparedLoop, w: np.ndarray, lw: np.ndarray, depth: int = 30):
    """Insert midpoints wherever arg(1 + L) jumps by more than π/4 between samples."""
    for _ in range(depth):
        step = np.abs(np.angle((1.0 + lw[1:]) / (1.0 + lw[:-1])))
        big = np.flatnonzero((step > np.pi / 4) & (np.diff(w) > 1e-13 * w[1:]))
        if big.size == 0:
            break
        mid = 0.5 * (w[big] + w[big + 1])
        lm = pl.response(mid)
        w = np.insert(w, big + 1, mid)
        lw = np.insert(lw, big + 1, lm)
    return w, lw


def _brackets(w, f, band, fun, *, candidate=None, strict=False):
    """Sign-change brackets of sampled f, plus pairs hidden between samples near resonances."""
    neg = f < 0
    if strict:
        sc = ((f[:-1] < 0) & (f[1:] > 0)) | ((f[:-1] > 0) & (f[1:] < 0))
    else:
        sc = neg[:-1] != neg[1:]
    if candidate is not None:
        sc &= candidate[:-1] | candidate[1:]
    out = [np.stack([w[:-1][sc], w[1:][sc]], axis=1)]
    if w.size >= 3 and band.size:
        af = np.abs(f)
        k = np.arange(1, w.size - 1)
        same = (neg[k - 1] == neg[k]) & (neg[k + 1] == neg[k])
        local = same & (af[k] < af[k - 1]) & (af[k] < af[k + 1]) & (af[k] < 0.5)
        if candidate is not None:
            local &= candidate[k]
        inband = np.any(
            (w[k][:, None] >= band[None, :, 0]) & (w[k][:, None] <= band[None, :, 1]), 1
        )
        for i in k[local & inband]:
            sgn = 1.0 if f[i] > 0 else -1.0
            res = minimize_scalar(
                lambda x, s=sgn: s * float(fun(np.array([x]))[0]),
                bounds=(w[i - 1], w[i + 1]),
                method="bounded",
                options={"xatol": 1e-13 * w[i]},
            )
            if res.fun < 0:
                out.append(np.array([[w[i - 1], res.x], [res.x, w[i + 1]]]))
    return _stack(out)
