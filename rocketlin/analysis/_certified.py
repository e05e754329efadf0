"""Certified bracketing of every crossing and of the Nyquist argument change (modal path).

On an interval I = [a, b] of the frequency axis with midpoint m and half-width h, the bounds of
:mod:`rocketlin.analysis._bounds` place every L(jω), ω ∈ I, in the disk of radius
ρ = h·max|L'| around L(jm) (plus an evaluation-error allowance). An interval is *resolved* for

- gain crossings when the disk misses the unit circle, or when |L|² is provably monotone on I
  (|d|L|²/dω| at m exceeds h·max|d²|L|²/dω²|), so that a crossing exists iff the end values
  straddle 1, and then it is unique;
- phase crossings when the disk misses the ray (−∞, 0] (or lies inside |L| < floor), or when
  Im L is provably monotone, so that a zero of Im L exists iff the end values have opposite
  signs, and is unique;
- the Nyquist count when ρ < 0.9|1 + L(jm)|: the arc of 1 + L over I then stays in a disk that
  excludes 0, so its argument change is the principal value of arg(F(b)/F(a)).

Unresolved intervals are halved. This proves (up to the stated floating-point allowance) that the
brackets found contain every crossing of the residue form, each exactly one, however narrow: no
grid density has to be guessed. Beyond ω_max a tail bound shows there is nothing left to find
(continuous loops); discrete loops end at π/Δt. Degenerate loops (L real on a whole interval,
tangencies) exhaust a refinement budget and are reported unresolved, never looped on forever.
"""

from __future__ import annotations

import numpy as np

from ._bounds import _distances, markov_bounds, markov_data, rational_bounds
from ._scan import (
    Scan,
    _arc_winding,
    _default_omega_max,
    _merge,
    _real_at_symmetry_points,
    _segments,
    _stack,
)
from .grid import frequency_grid
from .response import PreparedLoop

_EVAL_TOL = 1e-11  # relative evaluation-error allowance of the residue sum
_MIN_REL_WIDTH = 1e-13  # intervals narrower than this (relative) are reported unresolved
_MAX_LEVELS = 80
_TAIL_EXTENSIONS = 12
_MAX_INTERVALS = 100_000  # live intervals per refinement level
# multiples of ζ·ω_n around each lightly damped pole where extra samples are taken
_PEAK_OFFSETS = tuple(np.round(np.arange(0.0, 3.0, 0.1), 1)) + (3.5, 4.0, 5.0, 6.0, 8.0, 12.0, 20.0)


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
        g0, g1, g2, s1 = rational_bounds(pl, a, b, absr, mk)
        eps_v = tol * (abs(pl.d) + s1)
        eps_d = tol * g1 + pl.delay * eps_v
        m0, m1, m2 = _taylor_tighten(pl.delay, h, lm, dlm, g0, g1, g2, eps_v, eps_d)
        rho = np.minimum(m1 * h, h * (np.abs(dlm) + eps_d) + 0.5 * h * h * m2) * (1 + 1e-9) + eps_v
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
    # The partition is only as fine as the proof needs; the samples also seed the search for
    # each mode's peak (classification), so lightly damped poles get a dense cluster of them.
    dense = frequency_grid(pl, omega_max=wmax, points_per_decade=10, cluster_offsets=_PEAK_OFFSETS)
    dense = dense[~_in_gaps(dense, gaps)]
    samples_w.append(dense)
    samples_l.append(pl.response(dense))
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


def _in_gaps(w: np.ndarray, gaps) -> np.ndarray:
    """Mask of the frequencies inside an excluded gap around a boundary pole."""
    out = np.zeros(w.shape, bool)
    for lo, hi in gaps:
        out |= (w >= lo) & (w <= hi)
    return out


def _taylor_tighten(tau, h, lm, dlm, g0, g1, g2, eps_v, eps_d):
    """Bounds (M0, M1, M2) on |L|, |L'|, |L''| over each interval (midpoint m, half-width h).

    The term-by-term bounds (G0, G1, G2) of the delay-free part G (:mod:`._bounds`) lose the
    cancellation between residues (large residues of low poles that cancel at high ω); the
    values at m keep it. With L = G·e^{−jωτ}: |G(m)| = |L(m)| and |G'(m)| = |L'(m) + jτL(m)|
    (each up to its evaluation allowance), so on the interval |G'| ≤ |G'(m)| + h·G2 and
    |G| ≤ |G(m)| + h·max|G'| (mean value theorem); the product rule then gives
    |L'| ≤ max|G'| + τ max|G| and |L''| ≤ G2 + 2τ max|G'| + τ² max|G|. Each bound is the
    smaller of the term-by-term one and the midpoint one, so it stays rigorous."""
    dg_m = np.abs(dlm + 1j * tau * lm) + eps_d + tau * eps_v if tau else np.abs(dlm) + eps_d
    g1t = np.minimum(g1, dg_m + h * g2)
    g0t = np.minimum(g0, np.abs(lm) + eps_v + h * g1t)
    return g0t, g1t + tau * g0t, g2 + 2.0 * tau * g1t + tau * tau * g0t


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
