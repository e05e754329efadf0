"""Stability certificate of the closed loop 1 + L = 0: Nyquist count and eigenvalues must agree.

**Nyquist count.** The contour runs up the imaginary axis (ω from −∞ to ∞; the unit circle for
discrete loops), with small indentations into the unstable side around open-loop poles on the
boundary (so those count as stable), and closes through the right half plane. With
P = open-loop eigenvalues of A strictly in the right half plane (outside the unit circle) and N
the clockwise encirclements of −1 by L, the closed loop has Z = N + P unstable poles. This
follows from det(sI − A_cl) = det(sI − A)·(1 + L(s))/(1 + d) (matrix determinant lemma),
so P is counted from A and hidden (uncontrollable or unobservable) modes are accounted for.
N comes from the argument change of 1 + L along the upper half contour (the lower half mirrors
it): on the modal path each frequency interval's argument change is proven to be the principal
value of arg(F(b)/F(a)) (:mod:`rocketlin.analysis._certified`); the indentations are evaluated on
their small arcs; the tail and the closing arc are bounded.

**Eigenvalues.** A_cl = A − b (1 + d)⁻¹ c. A delay is included exactly as a shift register
for discrete loops, and by cascaded [4/4] Padé sections for continuous ones
(:mod:`rocketlin.analysis._pade`: the order is chosen so the phase error stays below 0.5° up to
the highest gain crossover, which keeps the unstable-pole count of the exact delay).

From ``SECULAR_MIN_ORDER`` closed-loop states on, a modal loop's eigenvalues come from the
secular equation instead (:mod:`rocketlin.analysis._secular`): closing the loop is a rank-one
update of the open loop's modal form, so its poles are the zeros of 1 + L (times the Padé
denominators), found by the Aberth iteration in O(n²) and proven by inclusion discs. When a disc
touches the boundary band, or the iteration fails, the dense solve above decides; the dense
solve stays the oracle of the tests.

Both counts must agree: Z_eig ≤ Z_Nyquist ≤ Z_eig + (closed-loop poles on the boundary);
otherwise :class:`~rocketlin.errors.AnalysisError` is raised. ``stable`` means asymptotically
stable: no closed-loop pole on or beyond the boundary (relative tolerance 1e-8).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._frozen import frozen_array, value_object
from ..errors import AnalysisError
from ._pade import SECTION_ORDER, choose_sections, pade_coefficients, pade_state_space, series
from ._results import ToDict
from ._scan import Scan
from ._secular import secular_roots
from .crossings import Crossings, crossings_and_scan
from .response import PreparedLoop, prepare_loop

__all__ = ["StabilityCertificate", "nyquist_certificate"]

_CL_TOL = 1e-8
SECULAR_MIN_ORDER = 100
"""Closed-loop states from which the certificate counts poles by the secular equation (the
dense eigenvalue solve below; measured crossover, benchmarks/README.md)."""
_PADE_TOL_DEG = 0.5


@value_object
@dataclass(frozen=True)
class StabilityCertificate(ToDict):
    """Closed-loop stability proven two ways.

    Attributes
    ----------
    stable : bool
        Asymptotically stable closed loop (no pole on or beyond the stability boundary).
    open_loop_unstable : int
        P, open-loop eigenvalues strictly beyond the boundary.
    encirclements : int
        N, clockwise encirclements of −1 by L.
    nyquist_unstable : int
        Z = N + P from the Nyquist count.
    eigen_unstable : int
        Closed-loop eigenvalues strictly beyond the boundary.
    marginal : int
        Closed-loop eigenvalues on the boundary (within a relative 1e-8).
    closed_loop_poles : ndarray of complex, shape (n_cl,)
        Eigenvalues of A_cl (rad/s, or z-plane for discrete loops); Padé states included.
    pade_order : int
        Padé states used for a continuous delay (0 when exact).
    winding : float
        The measured N before rounding (a non-integer value flags a pole of 1 + L on the axis).
    certified : bool
        True when the Nyquist count is proven (certified scan with every interval resolved).
    notes : tuple of str
    """

    stable: bool
    open_loop_unstable: int
    encirclements: int
    nyquist_unstable: int
    eigen_unstable: int
    marginal: int
    closed_loop_poles: np.ndarray
    pade_order: int
    winding: float
    certified: bool
    notes: tuple[str, ...] = ()


def nyquist_certificate(
    loop,
    *,
    delay: float = 0.0,
    method: str = "auto",
    pade_tol_deg: float = _PADE_TOL_DEG,
) -> StabilityCertificate:
    """Certify closed-loop stability of 1 + L = 0 by the Nyquist count and by eigenvalues.

    Parameters
    ----------
    loop : PreparedLoop or any form :func:`prepare_loop` accepts
    delay : float
        Exact delay τ in s.
    method : str
        Crossing/scan method (see :func:`find_crossings`).
    pade_tol_deg : float
        Largest Padé phase error (degrees) allowed up to the highest gain crossover (one
        section when there is none). When the Nyquist and eigenvalue counts disagree (also
        when the Nyquist count is unresolved), the eigenvalue count is repeated at a tenth, then
        a hundredth of it (noted) before the disagreement is raised.

    Returns
    -------
    StabilityCertificate

    Raises
    ------
    AnalysisError
        The two counts disagree, or the Nyquist count could not be resolved.
    """
    pl = prepare_loop(loop, delay=delay)
    crossings, scan = crossings_and_scan(pl, method=method)
    return certify(pl, crossings, scan, pade_tol_deg=pade_tol_deg)


def closed_loop_matrix(pl: PreparedLoop, *, omega_top: float, pade_tol_deg: float = _PADE_TOL_DEG):
    """(A_cl, Padé states) of the loop closed by u = −y; the delay included as documented."""
    A, b, c, d = np.asarray(pl.A), np.asarray(pl.b), np.asarray(pl.c), pl.d
    extra = 0
    if pl.dt is not None and pl.delay_samples:
        k = pl.delay_samples
        Ad = np.eye(k, k, -1)
        bd = np.zeros(k)
        bd[0] = 1.0
        cd = np.zeros(k)
        cd[-1] = 1.0
        A, b, c, d = series(Ad, bd, cd, 0.0, A, b, c, d)
    elif pl.dt is None and pl.delay:
        q = choose_sections(pl.delay, omega_top, tol_deg=pade_tol_deg)
        Ap, bp, cp, dp = pade_state_space(pl.delay, q)
        A, b, c, d = series(Ap, bp, cp, dp, A, b, c, d)
        extra = q * SECTION_ORDER
    return A - np.outer(b, c) / (1.0 + d), extra


def _closed_loop_count(pl: PreparedLoop, omega_top: float, tol_deg: float):
    """(closed-loop poles, marginal count, unstable count, Padé states) at a Padé tolerance."""
    found = _secular_count(pl, omega_top, tol_deg)
    if found is not None:
        return found
    Acl, extra = closed_loop_matrix(pl, omega_top=omega_top, pade_tol_deg=tol_deg)
    lam = np.linalg.eigvals(Acl).astype(complex) if Acl.size else np.zeros(0, complex)
    if pl.dt is None:
        dist = lam.real
        scale = 1e-3 * max(float(np.max(np.abs(lam), initial=0.0)), 1e-12)
        marginal_mask = np.abs(dist) <= _CL_TOL * np.maximum(np.abs(lam), scale)
    else:
        dist = np.abs(lam) - 1.0
        marginal_mask = np.abs(dist) <= _CL_TOL
    return lam, int(np.sum(marginal_mask)), int(np.sum((dist > 0) & ~marginal_mask)), extra


def _secular_count(pl: PreparedLoop, omega_top: float, tol_deg: float):
    """The closed-loop count from the secular equation (module docstring), or None.

    Used on the modal path from ``SECULAR_MIN_ORDER`` closed-loop states (below it the dense
    solve is as fast); None (dense fallback) for a discrete loop with a delay, or when an
    inclusion disc touches the boundary band, so that every count it gives is proven.
    """
    if pl.path != "modal" or (pl.dt is not None and pl.delay_samples):
        return None
    pade, extra = None, 0
    if pl.dt is None and pl.delay:
        q = choose_sections(pl.delay, omega_top, tol_deg=tol_deg)
        pade, extra = (pade_coefficients(), pl.delay / q, q), q * SECTION_ORDER
    if pl.nstates + extra < SECULAR_MIN_ORDER:
        return None
    found = secular_roots(pl.poles, pl.residues, pl.d, pade=pade)
    if found is None:
        return None
    z, r = found.roots, found.radii
    if pl.dt is None:
        band = _CL_TOL * np.maximum(np.abs(z) + r, 1e-3 * float(np.max(np.abs(z), initial=1e-12)))
        left, right = z.real + r < -band, z.real - r > band
    else:
        left, right = np.abs(z) + r < 1.0 - _CL_TOL, np.abs(z) - r > 1.0 + _CL_TOL
    if not np.all(left | right):
        return None
    return z, 0, int(np.sum(right)), extra


def certify(
    pl: PreparedLoop, crossings: Crossings, scan: Scan, *, pade_tol_deg: float = _PADE_TOL_DEG
) -> StabilityCertificate:
    """The certificate from an existing scan (used by :func:`stability_margins`)."""
    notes = []
    P = pl.n_unstable_poles
    raw = -scan.winding_half / np.pi
    N = int(np.round(raw))
    resolved = abs(raw - N) < 0.05 and scan.nyquist_resolved
    omega_top = float(max(crossings.gain_frequencies, default=0.0))
    # The Padé cascade is sized for the axis up to the highest gain crossover; unstable roots
    # off the axis can need more. When the counts disagree, tighten the tolerance (more
    # sections) before calling it a disagreement. An unresolved Nyquist count (the contour
    # through −1) is checked the same way, though its disagreement is no error (below).
    for tol in (pade_tol_deg, pade_tol_deg / 10.0, pade_tol_deg / 100.0):
        lam, marginal, z_eig, extra = _closed_loop_count(pl, omega_top, tol)
        if not (pl.delay and pl.dt is None) or z_eig <= N + P <= z_eig + marginal:
            break
    if tol != pade_tol_deg:
        notes.append(f"Padé tolerance tightened to {tol:g}° for the eigenvalue count")
    z_nyq = N + P
    if extra:
        notes.append(f"delay {pl.delay} s replaced by {extra}-state Padé cascade for eigenvalues")
    if not resolved:
        notes.append(f"Nyquist winding {raw:.4f} not resolved (pole of 1 + L on the contour?)")
        if marginal == 0:
            raise AnalysisError(
                f"loop {pl.name!r}: the Nyquist count could not be resolved (winding {raw:.4f},"
                f" {len(scan.unresolved)} unresolved interval(s)) and no closed-loop pole lies on"
                " the stability boundary"
            )
    elif not (z_eig <= z_nyq <= z_eig + marginal):
        raise AnalysisError(
            f"loop {pl.name!r}: stability certificate disagrees: Nyquist gives Z = N + P ="
            f" {N} + {P} = {z_nyq} unstable closed-loop poles, eigenvalues give {z_eig}"
            f" (+{marginal} on the boundary)" + (f"; Padé order {extra}" if extra else "")
        )
    stable = z_eig == 0 and marginal == 0 and (z_nyq == 0 or not resolved)
    return StabilityCertificate(
        stable=bool(stable),
        open_loop_unstable=P,
        encirclements=N,
        nyquist_unstable=z_nyq,
        eigen_unstable=z_eig,
        marginal=marginal,
        closed_loop_poles=frozen_array(lam, dtype=complex),
        pade_order=extra,
        winding=float(raw),
        certified=bool(scan.proven and resolved),
        notes=tuple(notes),
    )
