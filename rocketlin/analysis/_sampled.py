"""Sampled bracketing for loops without a residue form (Schur path: defective A).

No residue bounds exist, so it samples a dense pole-aware grid, brackets sign changes, and —
because two crossings inside one grid interval give no sign change — checks every local minimum of
|log|L|| and of |sin ∠L| near 0 that lies within the cluster band of a lightly damped pole by a
bounded scalar minimisation between the neighbouring grid points (a lobe that pokes through 0 dB or
−180° between grid points has such an extremum). Nyquist phase steps are bisected until below π/4.
It is marked not certified.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

from ._scan import (
    Scan,
    _arc_winding,
    _default_omega_max,
    _real_at_symmetry_points,
    _segments,
    _stack,
)
from .grid import frequency_grid
from .response import PreparedLoop

_TAIL_EXTENSIONS = 12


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
    # the smallest pole off the boundary sets the indentation radius; a multiple boundary pole
    # split by rounding (z = 1 ± 1e-15j, a double integrator at ±δ) lies inside its indentation
    off = pl.poles[~pl._axis_mask()]
    if pl.dt is None:
        ref = np.abs(off)
    else:
        ref = np.abs(np.log(off[np.abs(off) > 1e-300]) / pl.dt)
    ref = float(ref[ref > 0].min()) if np.any(ref > 0) else 1.0

    def radius(w: float) -> float:
        return max(1e-6 * max(w, min(ref, wmax * 1e-3)), 100.0 * pl.boundary_spread(w))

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
