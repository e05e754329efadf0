"""Exact frequency response of a SISO open loop without polynomials.

The open loop is ``L(s) = G(s)·e^{−sτ}`` with ``G(s) = c (sI − A)⁻¹ b + d`` (continuous time) or
``L(z) = G(z)·z^{−k}``, ``z = e^{jωΔt}``, ``τ = kΔt`` (discrete time). The delay factor is exact.
A is transformed once, when the loop is *prepared*; each frequency then costs O(n) or O(n²):

* **modal path** (default when it is accurate). After diagonal balancing
  (``scipy.linalg.matrix_balance``), ``A = V Λ V⁻¹`` and

      G(x) = d + Σᵢ rᵢ / (x − λᵢ),     rᵢ = (c V)ᵢ (V⁻¹ b)ᵢ,

  O(n) per point and vectorised over frequencies as one matrix product. The residue form also
  gives rigorous bounds on |G|, |dG/dω| and |d²G/dω²| over a frequency interval, which
  :mod:`rocketlin.analysis.crossings` uses to prove that no crossing is missed. Its accuracy is
  governed by the eigenvector condition number κ₁(V) (error ≈ n·ε·κ·Σ|rᵢ|/|x − λᵢ|), so the
  path is taken only when the LAPACK estimate of κ₁(V) is at most ``1e8`` and, for κ above 1e4
  (where the a-priori bound n·ε·κ is no longer negligible), the residue sum matches a dense solve
  of ``(xI − A) y = b`` beside the most lightly damped pole to a relative 1e-8.
  When A is reducible (block triangular after a permutation, as open loops broken at the
  actuator usually are: each bending mode is its own 2×2 block), the eigendecomposition is built
  block by block in O(n²) (:mod:`rocketlin.analysis._blocks`); otherwise by dense LAPACK.
  A *nearly defective* eigenvalue (a rigid double integrator, split by rounding into ±δ with
  δ ≈ √(ε‖A‖)‖A‖^{1/2}) passes the κ test but gives two poles with huge residues that cancel:
  when a cluster of poles within 1e-6·max|λ| of each other loses more than four digits to that
  cancellation (at the distance of the nearest other pole), the residue form is refused and the
  Schur path is taken.
* **Schur path** (fallback: defective or nearly defective A, e.g. a rigid double integrator).
  The complex Schur form ``A = Z T Zᴴ`` (unitary, backward stable) turns each frequency into one
  triangular solve ``(xI − T) y = Zᴴ b``, O(n²), done by back substitution vectorised over all
  frequencies. This is the triangular variant of the Hessenberg method of Laub (1981) and Misra &
  Patel (1988): one O(n³) reduction, then O(n²) per frequency. A defective eigenvalue on the
  stability boundary appears on the diagonal of T split by rounding (±δ or ±jδ for a double
  integrator), so each eigenvalue near the boundary gets its rounding radius
  min(κᵢ·n·ε·‖A‖₁, √(nε)·‖A‖₁), κᵢ = ‖xᵢ‖‖yᵢ‖/|yᵢᴴxᵢ| its condition number from T's right and
  left eigenvectors (Wilkinson, *The algebraic eigenvalue problem*, 1965, §2.8; the square-root
  cap is the largest split of a defective pair by a backward error n·ε·‖A‖): a pole closer to the
  boundary than its radius is *on* it (the Nyquist contour indents around it, P does not count
  it), and its frequency snaps to the boundary point it cannot be told apart from.

References: A. J. Laub, "Efficient multivariable frequency response computations", IEEE TAC 26
(1981); P. Misra and R. V. Patel, "A determinant identity and its application in evaluating
frequency response matrices", SIAM J. Matrix Anal. Appl. 9 (1988).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np
import scipy.linalg as sla

from .._frozen import frozen_array
from ..errors import AnalysisError
from ._adapt import siso_arrays
from ._blocks import block_eig, block_order

__all__ = ["PreparedLoop", "prepare_loop"]

_KAPPA_MAX = 1e8  # largest eigenvector condition number accepted for the modal path
_REP_TOL = 1e-8  # largest relative mismatch against dense solves accepted for the modal path
_KAPPA_TRUST = 1e4  # below this κ the a-priori error bound n·ε·κ is used instead of test solves
_CLUSTER_LINK = 1e-6  # poles closer than this × max|λ| are tested for a defective cluster
_DEFECTIVE_LOSS = 1e4  # cancellation in a cluster's residue sum beyond which it is refused
_AXIS_TOL = 1e-9  # relative distance to the stability boundary below which a pole is "on" it
_CHUNK = 2_000_000  # complex entries per (points × states) work array


@dataclass(frozen=True, eq=False)
class PreparedLoop:
    """A SISO open loop transformed once for fast, exact frequency responses.

    Build it with :func:`prepare_loop`; every analysis function accepts it in place of a loop and
    then skips the O(n³) preparation.

    Attributes
    ----------
    name : str
        Name of the loop (for messages).
    dt : float or None
        Sample time in s (discrete loop) or None (continuous).
    delay : float
        Exact delay τ in s (for a discrete loop a whole number ``delay_samples`` of samples).
    delay_samples : int
        τ/Δt for a discrete loop, 0 for a continuous one.
    A, b, c : ndarray
        The balanced real realisation, shapes (n, n), (n,), (n,).
    d : float
        Feedthrough (dimensionless loop gain at infinite frequency).
    path : {'modal', 'schur'}
        Which evaluation the loop uses (module docstring).
    poles : ndarray of complex, shape (n,)
        Open-loop poles (eigenvalues of A): rad/s for continuous loops, z-plane for discrete ones.
    residues : ndarray of complex, shape (n,) or (0,)
        Residues rᵢ of the modal path (empty on the Schur path).
    eigvec_condition : float
        LAPACK 1-norm estimate of κ(V), dimensionless (inf when A is numerically defective).
    representation_error : float
        Largest relative mismatch of the modal residue sum against dense solves (0 on the Schur
        path, which is backward stable).
    boundary_tolerance : ndarray of float, shape (n,) or (0,)
        Rounding radius of each pole near the stability boundary (Schur path, module
        docstring; rad/s, or z-plane units for discrete loops); empty when none is needed.
    """

    name: str
    dt: float | None
    delay: float
    delay_samples: int
    A: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: float
    path: Literal["modal", "schur"]
    poles: np.ndarray
    residues: np.ndarray
    eigvec_condition: float
    representation_error: float
    _T: np.ndarray = field(repr=False)
    _bt: np.ndarray = field(repr=False)
    _ct: np.ndarray = field(repr=False)
    _pairs: tuple | None = field(default=None, repr=False)
    _eig: tuple | None = field(default=None, repr=False)  # (V, W) or (V, LU of V): modal path
    boundary_tolerance: np.ndarray = field(
        default_factory=lambda: frozen_array(np.zeros(0)), repr=False
    )

    @cached_property
    def eigenvectors(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(λ, V, W): eigenvalues of A and right/left eigenvectors with A V = V diag(λ), W = V⁻¹.

        On the modal path these are the preparation's own (λ = ``poles``; W from the block
        substitution or from the LU factors of V already computed, O(n³) once); on the Schur path
        one dense eigendecomposition, done on first use. Computed once per prepared loop and
        kept (the classifier's participation factors and residues use it).
        """
        n = self.nstates
        if n == 0:
            e = np.zeros((0, 0), complex)
            return np.zeros(0, complex), e, e
        if self._eig is not None:
            V, second = self._eig
            if isinstance(second, tuple):  # LU factors of V (dense modal path)
                W = sla.lu_solve(second, np.eye(n, dtype=complex), check_finite=False)
            else:
                W = second
            return self.poles, V, W
        lam, vl, vr = sla.eig(self.A, left=True, right=True)
        norm = np.einsum("ij,ij->j", vl.conj(), vr)
        norm = np.where(np.abs(norm) > 1e-300, norm, 1e-300)
        return lam.astype(complex), vr.astype(complex), vl.conj().T / norm[:, None]

    # ----------------------------------------------------------------- sizes and pole sets
    @property
    def nstates(self) -> int:
        """Number of states n."""
        return int(self.A.shape[0])

    @property
    def is_discrete(self) -> bool:
        """True for a sampled loop."""
        return self.dt is not None

    @property
    def nyquist_frequency(self) -> float:
        """π/Δt in rad/s for a discrete loop, inf for a continuous one."""
        return np.inf if self.dt is None else float(np.pi / self.dt)

    @property
    def s_poles(self) -> np.ndarray:
        """Poles as continuous-time rad/s values (log(z)/Δt for discrete loops; z = 0 dropped)."""
        if self.dt is None:
            return self.poles
        p = self.poles[np.abs(self.poles) > 1e-300]
        return np.log(p) / self.dt

    def boundary_distance(self) -> np.ndarray:
        """Signed distance of each pole past the stability boundary, shape (n,).

        Re λ (continuous) or |λ| − 1 (discrete): positive means unstable.
        """
        if self.dt is None:
            return self.poles.real
        return np.abs(self.poles) - 1.0

    def _tolerance(self) -> np.ndarray:
        """Rounding radius of each pole (zeros where none was computed)."""
        tol = np.asarray(self.boundary_tolerance)
        return tol if tol.shape == self.poles.shape else np.zeros(self.poles.shape)

    def _axis_mask(self) -> np.ndarray:
        dist = self.boundary_distance()
        if self.dt is None:
            scale = max(float(np.max(np.abs(self.poles), initial=0.0)), 1e-12) * 1e-3
            tol = _AXIS_TOL * np.maximum(np.abs(self.poles), scale)
        else:
            tol = np.full(self.poles.shape, _AXIS_TOL)
        return np.abs(dist) <= np.maximum(tol, self._tolerance())

    def _axis_frequencies_all(self) -> tuple[np.ndarray, np.ndarray]:
        """(frequency ω ≥ 0 of every boundary pole, its rounding radius in rad/s)."""
        mask = self._axis_mask()
        p, tol = self.poles[mask], self._tolerance()[mask]
        if self.dt is None:
            w = np.abs(p.imag)
        else:
            w = np.abs(np.angle(p)) / self.dt
            tol = np.maximum(tol, _AXIS_TOL * np.pi) / self.dt
            # a multiple pole at z = 1 (rigid body in vacuum) splits by rounding into 1 ± εj
            top = np.pi / self.dt
            w = np.where(top - w <= tol, top, w)
        return np.where(w <= tol, 0.0, w), tol

    def boundary_spread(self, w: float) -> float:
        """Largest distance (rad/s) from the boundary point at frequency ``w`` of the boundary
        poles snapped to it: an indentation around ``w`` must be wider than this."""
        freq, tol = self._axis_frequencies_all()
        near = np.abs(freq - w) <= np.maximum(tol, 1e-9 * max(w, 1e-12))
        p = self.poles[self._axis_mask()][near]
        if p.size == 0:
            return 0.0
        if self.dt is None:
            return float(np.max(np.abs(p - 1j * np.sign(p.imag + 0.0) * w)))
        return float(np.max(np.abs(p - np.exp(1j * np.sign(np.angle(p)) * w * self.dt)))) / self.dt

    @property
    def n_unstable_poles(self) -> int:
        """P: open-loop poles strictly outside the stability region (boundary poles excluded)."""
        return int(np.sum((self.boundary_distance() > 0) & ~self._axis_mask()))

    @property
    def axis_pole_frequencies(self) -> np.ndarray:
        """Distinct frequencies ω ≥ 0 (rad/s) of poles on the stability boundary (sorted).

        Integrators give ω = 0; undamped modes give ω = Im λ (continuous) or arg(λ)/Δt
        (discrete). The response is infinite there; these points are excluded from the search.
        """
        w, tol = self._axis_frequencies_all()
        order = np.argsort(w)
        w, tol = w[order], tol[order]
        if w.size == 0:
            return frozen_array(w)
        gap = np.maximum(1e-9 * np.maximum(w[1:], 1e-12), np.maximum(tol[1:], tol[:-1]))
        keep = np.concatenate([[True], np.diff(w) > gap])
        return frozen_array(w[keep])

    # ----------------------------------------------------------------- evaluation
    def rational(self, x: np.ndarray) -> np.ndarray:
        """G(x) without the delay at complex points x (s in rad/s, or z), shape (m,)."""
        return self._rational(np.atleast_1d(np.asarray(x, dtype=complex)), derivative=False)[0]

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """The full L(x) = G(x)·e^{−xτ} (continuous) or G(x)·x^{−k} (discrete), shape (m,)."""
        x = np.atleast_1d(np.asarray(x, dtype=complex))
        g = self._rational(x, derivative=False)[0]
        if self.dt is None:
            return g * np.exp(-x * self.delay) if self.delay else g
        return g * x ** (-self.delay_samples) if self.delay_samples else g

    def response(self, omega: np.ndarray) -> np.ndarray:
        """L(jω) (continuous) or L(e^{jωΔt}) (discrete), exact delay included.

        Parameters
        ----------
        omega : array_like, shape (m,)
            Frequencies in rad/s.

        Returns
        -------
        ndarray of complex, shape (m,)
        """
        return self.response_derivative(omega, derivative=False)[0]

    def response_derivative(
        self, omega: np.ndarray, *, derivative: bool = True
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """L and dL/dω (per rad/s) at frequencies ``omega`` (rad/s), each shape (m,)."""
        omega = _check_omega(omega)
        x = np.exp(1j * omega * self.dt) if self.dt is not None else 1j * omega
        g, dg = self._rational(x, derivative=derivative)
        rot = np.exp(-1j * omega * self.delay) if self.delay else None
        if derivative:
            dx = 1j * self.dt * x if self.dt is not None else 1j
            dl = dg * dx - 1j * self.delay * g if self.delay else dg * dx
        else:
            dl = None
        if rot is not None:
            g = g * rot
            dl = dl * rot if dl is not None else None
        return g, dl

    def _rational(self, x: np.ndarray, *, derivative: bool):
        x = x.ravel()
        n = self.nstates
        g = np.full(x.shape, self.d, dtype=complex)
        dg = np.zeros(x.shape, dtype=complex) if derivative else None
        if n == 0 or x.size == 0:
            return g, dg
        step = max(1, _CHUNK // n)
        for lo in range(0, x.size, step):
            sl = slice(lo, lo + step)
            if self.path == "modal" and self._pairs is not None:
                _add_pair_form(self._pairs, x[sl], g[sl], None if dg is None else dg[sl])
            elif self.path == "modal":
                inv = np.reciprocal(x[sl, None] - self.poles[None, :])
                g[sl] += inv @ self.residues
                if derivative:
                    dg[sl] = -(inv * inv) @ self.residues
            else:
                y = _back_substitute(self._T, x[sl], np.broadcast_to(self._bt, (x[sl].size, n)))
                g[sl] += y @ self._ct
                if derivative:
                    dg[sl] = -(_back_substitute(self._T, x[sl], y) @ self._ct)
        return g, dg


def prepare_loop(
    loop,
    *,
    delay: float = 0.0,
    dt: float | None = None,
    input: str | None = None,
    output: str | None = None,
    path: Literal["auto", "modal", "schur"] = "auto",
) -> PreparedLoop:
    """Transform a SISO open loop once for exact, fast frequency responses.

    Parameters
    ----------
    loop : LinearSystem, control.StateSpace, control.TransferFunction, (A, B, C, D) or PreparedLoop
        The open loop L broken at the actuator command; the closed loop is 1 + L = 0.
    delay : float
        Exact input/output delay τ in s (≥ 0); a whole number of samples for discrete loops.
    dt : float or None
        Sample time in s for ``(A, B, C, D)`` arrays of a discrete loop (other forms carry it).
    input, output : str, optional
        Names selecting one loop of a multi-input/multi-output LinearSystem.
    path : {'auto', 'modal', 'schur'}
        Evaluation path (module docstring); 'auto' takes the modal one when it is accurate.
        Asking for 'modal' on a loop where it is not accurate raises AnalysisError.

    Returns
    -------
    PreparedLoop

    Raises
    ------
    AnalysisError
        Non-SISO loop, NaN/inf entries, negative delay, improper closed loop (D = −1), delay of a
        discrete loop that is not a whole number of samples.
    """
    if isinstance(loop, PreparedLoop):
        if delay and delay != loop.delay:
            raise AnalysisError(
                f"loop {loop.name!r} was prepared with delay {loop.delay} s; got delay={delay}"
            )
        return loop
    if path not in ("auto", "modal", "schur"):
        raise AnalysisError(f"path must be 'auto', 'modal' or 'schur'; got {path!r}")
    arr = siso_arrays(loop, delay=delay, dt=dt, input=input, output=output)
    n = arr.A.shape[0]
    if n:
        A, scale = sla.matrix_balance(arr.A, permute=False, separate=True)
        scale = scale[0]
        b, c = arr.b / scale, arr.c * scale
    else:
        A, b, c = arr.A, arr.b, arr.c
    common = dict(
        name=arr.name, dt=arr.dt, delay=arr.delay, delay_samples=arr.delay_samples, d=arr.d
    )
    modal = None if path == "schur" else _modal(A, b, c, arr.d)
    if modal is not None:
        lam, res, kappa, err, eig = modal
        if kappa <= _KAPPA_MAX and err <= _REP_TOL:
            empty = np.zeros(0, dtype=complex)
            return PreparedLoop(
                A=frozen_array(A), b=frozen_array(b), c=frozen_array(c), path="modal",
                poles=frozen_array(lam, dtype=complex), residues=frozen_array(res, dtype=complex),
                eigvec_condition=kappa, representation_error=err,
                _T=frozen_array(np.zeros((0, 0)), dtype=complex), _bt=empty, _ct=empty,
                _pairs=_conjugate_pairs(lam, res), _eig=eig, **common,
            )  # fmt: skip
        if path == "modal":
            raise AnalysisError(
                f"loop {arr.name!r}: the modal path is inaccurate (eigenvector condition number"
                f" {kappa:.3g}, residue mismatch {err:.3g}); use path='auto' or 'schur'"
            )
    else:
        kappa = np.inf
    T, Z = sla.schur(A, output="complex") if n else (np.zeros((0, 0), complex), np.eye(0))
    return PreparedLoop(
        boundary_tolerance=frozen_array(_boundary_tolerance(T, arr.dt)),
        A=frozen_array(A), b=frozen_array(b), c=frozen_array(c), path="schur",
        poles=frozen_array(np.diag(T), dtype=complex),
        residues=frozen_array(np.zeros(0), dtype=complex),
        eigvec_condition=float(kappa), representation_error=0.0,
        _T=frozen_array(T, dtype=complex), _bt=frozen_array(Z.conj().T @ b, dtype=complex),
        _ct=frozen_array(c @ Z, dtype=complex), **common,
    )  # fmt: skip


# --------------------------------------------------------------------- private helpers
def _check_omega(omega) -> np.ndarray:
    omega = np.atleast_1d(np.asarray(omega, dtype=float)).ravel()
    if not np.all(np.isfinite(omega)):
        raise AnalysisError("frequencies omega must be finite (rad/s)")
    return omega


def _modal(A: np.ndarray, b: np.ndarray, c: np.ndarray, d: float):
    """(poles, residues, κ₁(V) estimate, relative mismatch at test points, (V, W or LU of V))."""
    n = A.shape[0]
    if n == 0:
        return np.zeros(0, complex), np.zeros(0, complex), 1.0, 0.0, None
    found = _block_modal(A, b, c)
    if found is not None:
        lam, res, kappa, eig = found
    else:
        lam, V = np.linalg.eig(A)
        lam = lam.astype(complex)
        V = V.astype(complex)
        lu, piv, info = sla.lapack.zgetrf(V)
        if info != 0:
            return lam, np.zeros(n, complex), np.inf, np.inf, None
        anorm = float(np.abs(V).sum(axis=0).max())
        rcond, _ = sla.lapack.zgecon(lu, anorm, norm="1")
        kappa = np.inf if rcond <= 0 else float(1.0 / rcond)
        bt = sla.lu_solve((lu, piv), b.astype(complex), check_finite=False)
        res = (c @ V) * bt
        eig = (V, (lu, piv))
    if kappa > _KAPPA_MAX or not np.all(np.isfinite(res)) or _defective_cluster(lam, res):
        return lam, res, kappa, np.inf, None
    if kappa <= _KAPPA_TRUST:
        # error bound n·ε·κ is already far below _REP_TOL: skip the O(n³) test solve
        return lam, res, kappa, float(n * np.finfo(float).eps * kappa), eig
    err = 0.0
    for x in _test_points(lam):
        y = np.linalg.solve(x * np.eye(n) - A, b)
        exact = c @ y + d
        scale = abs(d) + np.sum(np.abs(res) / np.abs(x - lam))
        err = max(err, abs(exact - (d + np.sum(res / (x - lam)))) / scale)
    return lam, res, kappa, float(err), eig


def _defective_cluster(lam: np.ndarray, res: np.ndarray) -> bool:
    """True when poles within ``_CLUSTER_LINK``·max|λ| of each other carry residues whose sum
    loses more than ``_DEFECTIVE_LOSS`` to cancellation at the distance of the nearest other pole
    (a defective eigenvalue split by rounding: module docstring)."""
    n = lam.size
    if n < 2:
        return False
    link = _CLUSTER_LINK * max(float(np.max(np.abs(lam))), 1e-300)
    # a real loop's poles are symmetric about the real axis: search the upper half (and the
    # poles within the link of the axis, where a split pair ±jδ lies), sorted by real part
    upper = np.flatnonzero(lam.imag >= -link)
    order = upper[np.argsort(lam.real[upper], kind="stable")]
    re = lam.real[order]
    hi = np.searchsorted(re, re + link, side="right")
    for i in np.flatnonzero(hi > np.arange(order.size) + 1):
        for j in range(i + 1, int(hi[i])):
            p, q = order[i], order[j]
            if abs(lam[p] - lam[q]) > link:
                continue
            near = np.abs(lam - lam[p]) <= 2.0 * link
            far = np.abs(lam[~near] - lam[p])
            dist = float(far.min()) if far.size else max(abs(lam[p]), 1.0)
            x = lam[p] + dist
            terms = res[near] / (x - lam[near])
            if np.sum(np.abs(terms)) > _DEFECTIVE_LOSS * abs(np.sum(terms)):
                return True
    return False


def _boundary_tolerance(T: np.ndarray, dt: float | None) -> np.ndarray:
    """Rounding radius of each eigenvalue of upper-triangular T near the stability boundary
    (module docstring, Schur path); zero for the others."""
    n = T.shape[0]
    lam = np.diag(T)
    tol = np.zeros(n)
    if n == 0:
        return tol
    eps = np.finfo(float).eps
    norm = float(np.abs(T).sum(axis=0).max())
    cap = np.sqrt(n * eps) * norm
    dist = np.abs(lam.real) if dt is None else np.abs(np.abs(lam) - 1.0)
    for i in np.flatnonzero(dist <= cap):
        x = np.zeros(n, complex)
        y = np.zeros(n, complex)
        x[i] = y[i] = 1.0
        try:
            with np.errstate(all="ignore"):
                if i:
                    x[:i] = sla.solve_triangular(T[:i, :i] - lam[i] * np.eye(i), -T[:i, i])
                if i + 1 < n:
                    M = T[i + 1 :, i + 1 :] - lam[i] * np.eye(n - i - 1)
                    y[i + 1 :] = sla.solve_triangular(M.T, -T[i, i + 1 :], lower=True)
                kappa = float(np.linalg.norm(x) * np.linalg.norm(y))
        except (np.linalg.LinAlgError, ValueError):  # an exactly repeated diagonal entry
            kappa = np.inf
        tol[i] = cap if not np.isfinite(kappa) else min(kappa * n * eps * norm, cap)
    return tol


def _block_modal(A: np.ndarray, b: np.ndarray, c: np.ndarray):
    """(poles, residues, κ₁(V)) by the block-triangular path, or None (see ``_blocks``)."""
    blocks = block_order(A)
    if blocks is None:
        return None
    with np.errstate(all="ignore"):
        lam, V, W = block_eig(A, blocks)
        kappa = float(np.abs(V).sum(axis=0).max() * np.abs(W).sum(axis=0).max())
        probe = np.cos(np.arange(A.shape[0]) + 0.5)
        inverse_ok = np.linalg.norm(W @ (V @ probe) - probe) <= 1e-10 * kappa * np.linalg.norm(
            probe
        )
    if not (np.isfinite(kappa) and kappa <= _KAPPA_MAX and inverse_ok):
        return None
    return lam, (c @ V) * (W @ b), kappa, (V, W)


def _test_points(lam: np.ndarray) -> list[complex]:
    """One point off the poles: beside the most lightly damped pole (where the residue sum is
    most sensitive), else at the geometric mean pole magnitude."""
    osc = lam[np.abs(lam.imag) > 0]
    if osc.size:
        p = osc[np.argmin(np.abs(osc.real) / np.abs(osc))]
        return [complex(p.real + max(abs(p.real), 1e-6 * abs(p)), abs(p.imag))]
    mag = np.abs(lam)
    ref = float(np.exp(np.mean(np.log(mag[mag > 0])))) if np.any(mag > 0) else 1.0
    return [complex(0.3 * ref, ref)]


def _conjugate_pairs(lam: np.ndarray, res: np.ndarray):
    """Real poles and conjugate pairs of a real loop, for the pair form of the residue sum.

    A pair (λ, λ̄) with residues (r, r̄) contributes (αx − β)/((x − λ)(x − λ̄)) with α = 2 Re r,
    β = 2 Re(r λ̄): one complex reciprocal instead of two. Residues of a pair are symmetrised
    (r + conj r')/2, which makes L(−jω) = conj L(jω) exact. None when the poles do not pair up
    exactly (then the plain sum is used).
    """
    up = np.flatnonzero(lam.imag > 0)
    lo = np.flatnonzero(lam.imag < 0)
    single = np.flatnonzero(lam.imag == 0)
    if up.size != lo.size:
        return None
    ou = up[np.lexsort((lam[up].imag, lam[up].real))]
    ol = lo[np.lexsort((-lam[lo].imag, lam[lo].real))]
    if not np.array_equal(lam[ou], np.conj(lam[ol])):
        return None
    lu = lam[ou]
    r = 0.5 * (res[ou] + np.conj(res[ol]))
    alpha = 2.0 * r.real
    beta = 2.0 * (r * np.conj(lu)).real
    p = 2.0 * lu.real
    return tuple(frozen_array(v, dtype=complex if np.iscomplexobj(v) else float)
                 for v in (lam[single], res[single], lu, alpha, beta, p))  # fmt: skip


def _add_pair_form(pairs, x: np.ndarray, g: np.ndarray, dg: np.ndarray | None) -> None:
    """Add the residue sum (and its x-derivative) in pair form to g (and dg), in place."""
    ls, rs, lu, alpha, beta, p = pairs
    if ls.size:
        inv = np.reciprocal(x[:, None] - ls[None, :])
        g += inv @ rs
        if dg is not None:
            dg -= (inv * inv) @ rs
    if lu.size:
        iq = np.reciprocal((x[:, None] - lu[None, :]) * (x[:, None] - np.conj(lu)[None, :]))
        g += x * (iq @ alpha) - iq @ beta
        if dg is not None:
            iq2 = iq * iq
            # d/dx (αx − β)/Q = α/Q − (2αx² − (αp + 2β)x + pβ)/Q²
            dg += iq @ alpha - (2 * x * x * (iq2 @ alpha) - x * (iq2 @ (alpha * p + 2 * beta))
                                + iq2 @ (p * beta))  # fmt: skip


def _back_substitute(T: np.ndarray, x: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve (xₖ I − T) yₖ = rhsₖ for upper-triangular T at every point xₖ; shape (m, n)."""
    n = T.shape[0]
    y = np.empty(rhs.shape, dtype=complex)
    for i in range(n - 1, -1, -1):
        acc = rhs[:, i] + (y[:, i + 1 :] @ T[i, i + 1 :] if i + 1 < n else 0.0)
        y[:, i] = acc / (x - T[i, i])
    return y
