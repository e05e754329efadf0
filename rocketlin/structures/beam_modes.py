"""Free-free bending modes of a :class:`~rocketlin.structures.beam.BeamModel`, and their sampling.

Each lateral plane is an independent Euler–Bernoulli beam with two degrees of freedom per node,
the deflection w and the slope w' = dw/dx, ordered ``[w_0, w'_0, w_1, w'_1, …]`` (nodes ascending
in x). Cubic Hermite elements (:mod:`rocketlin.structures._hermite`) are assembled into the
stiffness K and consistent mass M; a point mass m_k adds m_k to the w entry of its node and its
rotary inertia (J_yy in the pitch plane, J_zz in the yaw plane) to the w' entry, from its kinetic
energy ½ m_k ẇ² + ½ J (ẇ')². A free-free beam has exactly two zero eigenvalues of
K φ = ω² M φ per plane (rigid translation w = 1 and rotation w = x): they are checked and dropped,
and the elastic modes are returned mass-normalised, φᵀ M φ = I and φᵀ K φ = diag(ω²).

Numerics: the pencil is solved with :func:`scipy.linalg.eigh` in shifted-inverse form,
M v = μ (K + σM) v with μ = 1/(ω² + σ) and σ the first elastic ω² estimated by a plain
``eigh(K, M)``, which resolves the low modes far better than the plain pencil on fine meshes; a
Rayleigh–Ritz step with the original K and M on the subspace found then makes the shapes
M-orthonormal to rounding. Slope DOFs are scaled by the mean element length during the solve
(an exact congruence). Below ~1000 elements the low frequencies are limited by discretisation,
not rounding (the cubic element converges as h⁴ in ω).

Mapping to the 6-DOF node convention (tx, ty, tz, rx, ry, rz), body frame, right-handed
(:mod:`rocketlin.frames`):

- pitch plane (x–z, stiffness ``ei_y``): tz = w, ry = −w' (a positive rotation about y turns +x
  towards −z);
- yaw plane (x–y, stiffness ``ei_z``): ty = w, rz = +w' (a positive rotation about z turns +x
  towards +y).

Translations come out in m/√kg, rotations in rad/√kg. Between nodes, :func:`sample_modes`
evaluates the element's own Hermite interpolation for w and its derivative for w', so sampled
translation and rotation are those of the finite element solution everywhere.

Eigenvector signs are fixed so that the translation at the forward end (largest x) is positive
(or, where that is negligible, the largest translation is positive).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .._frozen import frozen_array, value_object
from ..axes import PLANAR_AXES, PlanarAxis
from ..errors import ModelError
from ..vehicle.model import FEMBody, ModeSet, Station
from ._hermite import element_mass, element_stiffness, shape_functions
from .beam import BeamModel

__all__ = ["Plane", "BeamModes", "plane_matrices", "free_free_modes", "sample_modes"]

Plane = PlanarAxis
"""Bending plane: ``'pitch'`` = x–z plane (tz, ry), ``'yaw'`` = x–y plane (ty, rz)."""

_PLANES: tuple[Plane, ...] = PLANAR_AXES
_TRANSLATION = {"pitch": 2, "yaw": 1}  # index of tz / ty in (tx, ty, tz, rx, ry, rz)
_ROTATION = {"pitch": 4, "yaw": 5}  # index of ry / rz
_SLOPE_SIGN = {"pitch": -1.0, "yaw": 1.0}  # ry = −dtz/dx, rz = +dty/dx
_STATION_RTOL = 1e-9


@value_object
@dataclass(frozen=True)
class BeamModes:
    """Elastic free-free modes of a beam at its nodes (body frame, SI, mass-normalised).

    Parameters
    ----------
    x : ndarray, shape (n_nodes,)
        Node stations, m, ascending.
    frequencies : ndarray, shape (n_modes,)
        ω_i, rad/s, ascending.
    shapes : ndarray, shape (n_modes, n_nodes, 6)
        Node eigenvectors, DOFs (tx, ty, tz, rx, ry, rz): translations 1/√kg, rotations rad/(m·√kg).
    labels : tuple of str, length n_modes
        ``'bend<k>.pitch'`` (x–z plane) or ``'bend<k>.yaw'`` (x–y plane), k counted per plane.
    planes : tuple of {'pitch', 'yaw'}, length n_modes
        Plane of each mode.
    name : str
        Name of the beam the modes came from.
    """

    x: np.ndarray
    frequencies: np.ndarray
    shapes: np.ndarray
    labels: tuple[str, ...]
    planes: tuple[Plane, ...]
    name: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", frozen_array(self.x))
        object.__setattr__(self, "frequencies", frozen_array(self.frequencies))
        object.__setattr__(self, "shapes", frozen_array(self.shapes))
        object.__setattr__(self, "labels", tuple(self.labels))
        object.__setattr__(self, "planes", tuple(self.planes))
        n = self.frequencies.size
        if self.x.ndim != 1 or self.x.size < 2 or np.any(np.diff(self.x) <= 0.0):
            raise ModelError(f"beam modes {self.name!r}: x must be ascending, shape (n_nodes,)")
        if self.frequencies.shape != (n,) or self.shapes.shape != (n, self.x.size, 6):
            raise ModelError(
                f"beam modes {self.name!r}: need frequencies (n_modes,) rad/s and shapes"
                f" (n_modes, n_nodes={self.x.size}, 6); got {self.frequencies.shape} and"
                f" {self.shapes.shape}"
            )
        if len(self.labels) != n or len(set(self.labels)) != n or len(self.planes) != n:
            raise ModelError(f"beam modes {self.name!r}: need {n} distinct labels and {n} planes")
        if any(p not in _PLANES for p in self.planes):
            raise ModelError(f"beam modes {self.name!r}: planes must be 'pitch' or 'yaw'")

    @property
    def count(self) -> int:
        """Number of modes."""
        return int(self.frequencies.size)

    def select(self, indices: Sequence[int] | np.ndarray) -> BeamModes:
        """A new BeamModes keeping the modes at ``indices`` (in that order)."""
        idx = np.asarray(indices, dtype=int).reshape(-1)
        return BeamModes(
            x=self.x,
            frequencies=self.frequencies[idx],
            shapes=self.shapes[idx],
            labels=tuple(self.labels[i] for i in idx),
            planes=tuple(self.planes[i] for i in idx),
            name=self.name,
        )


def plane_matrices(beam: BeamModel, plane: Plane) -> tuple[np.ndarray, np.ndarray]:
    """Assembled stiffness and mass matrices of one bending plane.

    Parameters
    ----------
    beam : BeamModel
    plane : {'pitch', 'yaw'}
        ``'pitch'``: x–z plane, EI = ``beam.ei_y``, point rotary inertia J_yy, w = tz.
        ``'yaw'``: x–y plane, EI = ``beam.ei_z``, point rotary inertia J_zz, w = ty.

    Returns
    -------
    K : ndarray, shape (2·n_nodes, 2·n_nodes)
        Stiffness, DOFs ``[w_0, w'_0, w_1, w'_1, …]``: N/m, N/rad and N·m/rad blocks.
    M : ndarray, shape (2·n_nodes, 2·n_nodes)
        Consistent mass plus point masses: kg, kg·m and kg·m² blocks.
    """
    _check_plane(plane)
    ei = beam.ei_y if plane == "pitch" else beam.ei_z
    h = beam.lengths
    n_dof = 2 * beam.n_nodes
    dofs = 2 * np.arange(beam.n_elements)[:, None] + np.arange(4)[None, :]
    rows = np.broadcast_to(dofs[:, :, None], (beam.n_elements, 4, 4))
    cols = np.broadcast_to(dofs[:, None, :], (beam.n_elements, 4, 4))
    k = np.zeros((n_dof, n_dof))
    m = np.zeros((n_dof, n_dof))
    np.add.at(k, (rows, cols), element_stiffness(ei, h))
    np.add.at(m, (rows, cols), element_mass(beam.mass_per_length, h))
    j_axis = 1 if plane == "pitch" else 2
    for p, node in zip(beam.point_masses, beam.point_nodes, strict=True):
        m[2 * node, 2 * node] += p.mass
        m[2 * node + 1, 2 * node + 1] += p.inertia[j_axis]
    return k, m


def free_free_modes(
    beam: BeamModel,
    *,
    n_modes_per_plane: int | None = None,
    planes: Sequence[Plane] = _PLANES,
    rigid_rtol: float = 1e-6,
) -> BeamModes:
    """Elastic free-free bending modes of a beam, mass-normalised, ordered by frequency.

    Parameters
    ----------
    beam : BeamModel
    n_modes_per_plane : int, optional
        Keep the lowest this many elastic modes of each plane (default: all,
        2·n_nodes − 2 per plane).
    planes : sequence of {'pitch', 'yaw'}
        Planes to solve (default both). Equal frequencies keep this order.
    rigid_rtol : float
        The two lowest eigenvalues ω² of each plane count as rigid-body (zero) when their size
        is at most ``rigid_rtol`` times the first elastic eigenvalue (or at most the rounding
        level, ~ε·ω²_max, when that is larger: meshes finer than ~1000 elements lose accuracy
        in double precision because the assembled K carries rounding of that size).

    Returns
    -------
    BeamModes
        Frequencies rad/s (ascending), node shapes (n_modes, n_nodes, 6), labels
        ``'bend<k>.pitch'`` / ``'bend<k>.yaw'``.

    Raises
    ------
    ModelError
        Unknown plane, bad mode count, or a plane whose spectrum is not that of a free-free
        beam (not exactly two numerically zero eigenvalues).
    """
    planes = tuple(planes)
    for p in planes:
        _check_plane(p)
    if not planes or len(set(planes)) != len(planes):
        raise ModelError(f"{beam.label}: planes must be distinct 'pitch'/'yaw'; got {planes}")
    n_elastic = 2 * beam.n_nodes - 2
    if n_modes_per_plane is None:
        n_keep = n_elastic
    elif (
        not isinstance(n_modes_per_plane, int | np.integer)
        or not 1 <= n_modes_per_plane <= n_elastic
    ):
        raise ModelError(
            f"{beam.label}: n_modes_per_plane must be an integer from 1 to {n_elastic}"
            f" (2·n_nodes − 2 elastic modes per plane for {beam.n_nodes} nodes);"
            f" got {n_modes_per_plane!r}"
        )
    else:
        n_keep = int(n_modes_per_plane)
    if not (np.isfinite(rigid_rtol) and 0.0 < rigid_rtol < 1.0):
        raise ModelError(f"{beam.label}: rigid_rtol must be in (0, 1); got {rigid_rtol!r}")

    omegas, shapes, labels, plane_of = [], [], [], []
    for plane in planes:
        lam, vec = _solve_plane(beam, plane, n_keep, rigid_rtol)
        lam, vec = lam[2:], vec[:, 2:]
        node = np.zeros((n_keep, beam.n_nodes, 6))
        node[:, :, _TRANSLATION[plane]] = vec[0::2].T
        node[:, :, _ROTATION[plane]] = _SLOPE_SIGN[plane] * vec[1::2].T
        omegas.append(np.sqrt(lam))
        shapes.append(node)
        labels.extend(f"bend{k}.{plane}" for k in range(1, n_keep + 1))
        plane_of.extend([plane] * n_keep)
    omega = np.concatenate(omegas)
    order = np.argsort(omega, kind="stable")
    return BeamModes(
        x=beam.x,
        frequencies=omega[order],
        shapes=np.concatenate(shapes)[order],
        labels=tuple(labels[i] for i in order),
        planes=tuple(plane_of[i] for i in order),
        name=beam.name,
    )


def sample_modes(
    modes: BeamModes,
    stations: Mapping[str, float | Station] | Iterable[Station],
    *,
    body: FEMBody,
    damping: float | Sequence[float] | np.ndarray = 0.005,
    source: str | None = None,
) -> ModeSet:
    """Sample beam modes at named stations with the elements' Hermite interpolation.

    Parameters
    ----------
    modes : BeamModes
    stations : mapping of name → x (m) or :class:`~rocketlin.vehicle.model.Station`, or an
        iterable of Station
        Where to sample; only the axial station x (m, body frame) is used, and it must lie on
        the beam, x_min ≤ x ≤ x_max.
    body : FEMBody
        Which masses the beam model contains (recorded in the ModeSet).
    damping : float or array_like, shape (n_modes,)
        Modal damping ζ (≥ 0, fraction of critical); default 0.005 for every mode.
    source : str, optional
        Recorded as :attr:`ModeSet.source` (default: ``"beam FEM '<name>'"``).

    Returns
    -------
    ModeSet
        ``shapes`` (n_stations, 6, n_modes): tz, ry (pitch) and ty, rz (yaw) from the Hermite
        interpolation of w and its x-derivative; tx, rx zero. Mode order and labels as in
        ``modes``.
    """
    names, xs = _station_positions(stations)
    if not isinstance(body, FEMBody):
        raise ModelError(f"body must be a FEMBody; got {type(body).__name__}")
    zeta = np.asarray(damping, dtype=float)
    if zeta.ndim == 0:
        zeta = np.full(modes.count, float(zeta))
    if zeta.shape != (modes.count,) or not np.all(np.isfinite(zeta)) or np.any(zeta < 0.0):
        raise ModelError(
            f"damping must be a finite scalar or shape (n_modes,) = ({modes.count},) with values"
            f" >= 0 (fraction of critical); got {damping!r}"
        )
    x = modes.x
    span = x[-1] - x[0]
    tol = _STATION_RTOL * span
    outside = (xs < x[0] - tol) | (xs > x[-1] + tol)
    if np.any(outside):
        i = int(np.flatnonzero(outside)[0])
        raise ModelError(
            f"station {names[i]!r} at x = {xs[i]:g} m lies off the beam {modes.name!r}, which"
            f" spans x = {x[0]:g} … {x[-1]:g} m"
        )
    el = np.clip(np.searchsorted(x, xs, side="right") - 1, 0, x.size - 2)
    h = x[el + 1] - x[el]
    xi = np.clip((xs - x[el]) / h, 0.0, 1.0)
    n, dn = shape_functions(xi, h)  # (n_stations, 4)

    out = np.zeros((xs.size, 6, modes.count))
    for plane in _PLANES:
        it, ir, sign = _TRANSLATION[plane], _ROTATION[plane], _SLOPE_SIGN[plane]
        w = modes.shapes[:, :, it]  # (n_modes, n_nodes)
        slope = sign * modes.shapes[:, :, ir]
        # element nodal values (w_a, w'_a, w_b, w'_b) for each station: (n_stations, 4, n_modes)
        q = np.stack((w[:, el], slope[:, el], w[:, el + 1], slope[:, el + 1]), axis=1)
        q = np.transpose(q, (2, 1, 0))  # (n_modes, 4, n_stations) → (n_stations, 4, n_modes)
        out[:, it, :] = np.einsum("sk,skm->sm", n, q)
        out[:, ir, :] = sign * np.einsum("sk,skm->sm", dn, q)
    return ModeSet(
        frequencies=modes.frequencies,
        damping=zeta,
        stations=names,
        shapes=out,
        labels=modes.labels,
        body=body,
        source=f"beam FEM {modes.name!r}" if source is None else source,
    )


def _solve_plane(
    beam: BeamModel, plane: Plane, n_keep: int, rigid_rtol: float
) -> tuple[np.ndarray, np.ndarray]:
    """The 2 rigid-body and the lowest ``n_keep`` elastic eigenpairs of one plane, ascending.

    Pass 1 estimates the first elastic eigenvalue with a plain ``eigh(K, M)``; pass 2 solves the
    shifted-inverse pencil ``M v = μ (K + σM) v``, μ = 1/(ω² + σ), whose largest μ (lowest ω²)
    are resolved far better than by the plain pencil; a Rayleigh–Ritz step on the subspace found
    then gives shapes with φᵀMφ = I and φᵀKφ = diag(ω²) to rounding.
    """
    k, m = plane_matrices(beam, plane)
    n_dof = k.shape[0]
    scale = np.ones(n_dof)
    scale[1::2] = 1.0 / np.mean(beam.lengths)  # q = S q̃, q̃ = (w, h·w'): a congruence
    ks = k * scale[:, None] * scale[None, :]
    ms = m * scale[:, None] * scale[None, :]
    eps = np.finfo(float).eps
    try:  # pass 1: scale of the first elastic eigenvalue and of the largest one
        lam_max = scipy.linalg.eigh(ks, ms, eigvals_only=True, subset_by_index=[n_dof - 1] * 2)
        low = scipy.linalg.eigh(ks, ms, eigvals_only=True, subset_by_index=[0, 2])
        sigma = max(float(low[2]), 10.0 * n_dof * eps * float(lam_max[0]))
        n_want = n_keep + 2
        mu, vec = scipy.linalg.eigh(
            ms, ks + sigma * ms, subset_by_index=[n_dof - n_want, n_dof - 1]
        )
    except np.linalg.LinAlgError as exc:
        raise ModelError(
            f"{beam.label}, {plane} plane: eigensolver failed (mass matrix not positive"
            f" definite?): {exc}"
        ) from None
    # Rayleigh–Ritz on the computed subspace with the original K and M restores the
    # M-orthonormality of the higher modes (the shifted pencil resolves them less well).
    # The Ritz values (Rayleigh quotients) are the eigenvalues returned, so that φᵀKφ = diag(ω²).
    lam, ritz = scipy.linalg.eigh(vec.T @ ks @ vec, vec.T @ ms @ vec)
    vec = (vec @ ritz) * scale[:, None]

    # rounding level: assembling K leaves its rigid null space exact only to ~ε·ω²_max
    noise = max(eps * float(lam_max[0]), 10.0 * n_dof * eps * sigma)
    tol = max(rigid_rtol * abs(lam[2]), noise)
    if lam[2] <= tol or np.abs(lam[:2]).max() > tol:
        raise ModelError(
            f"{beam.label}, {plane} plane: not a free-free beam spectrum. A free-free beam has"
            " exactly 2 rigid-body modes (zero frequency) per plane; the lowest eigenvalues"
            f" ω² are {np.array2string(lam[:3], precision=4)} rad²/s² with zero tolerance"
            f" {tol:.3g} rad²/s². More than 2 near-zero values means a mechanism (an element with"
            " far too low EI); fewer means the model is constrained."
        )
    trans = vec[0::2]
    ref = trans[-1].copy()  # translation at the forward end
    weak = np.abs(ref) < 1e-8 * np.abs(trans).max(axis=0)
    if np.any(weak):
        pick = np.abs(trans).argmax(axis=0)
        ref = np.where(weak, trans[pick, np.arange(trans.shape[1])], ref)
    vec = vec * np.where(ref < 0.0, -1.0, 1.0)[None, :]
    return lam, vec


def _check_plane(plane: object) -> None:
    if plane not in _PLANES:
        raise ModelError(f"plane must be 'pitch' (x–z) or 'yaw' (x–y); got {plane!r}")


def _station_positions(stations) -> tuple[tuple[str, ...], np.ndarray]:
    """Names and axial positions (m) of stations given as a mapping or Station objects."""
    if isinstance(stations, Mapping):
        items = list(stations.items())
    else:
        items = []
        for s in stations:
            if not isinstance(s, Station):
                raise ModelError(
                    "stations must be a mapping name → x (m) or Station, or Station objects;"
                    f" got an item of type {type(s).__name__}"
                )
            items.append((s.name, s))
    names, xs = [], []
    for name, value in items:
        x = value.x if isinstance(value, Station) else value
        try:
            x = float(x)
        except (TypeError, ValueError):
            raise ModelError(f"station {name!r}: x must be a number in m; got {value!r}") from None
        if not np.isfinite(x):
            raise ModelError(f"station {name!r}: x must be finite (m); got {x!r}")
        names.append(str(name))
        xs.append(x)
    if not names:
        raise ModelError("stations: need at least one station to sample the modes at")
    if len(set(names)) != len(names):
        raise ModelError(f"stations: names must be distinct; got {names}")
    return tuple(names), np.asarray(xs, dtype=float)
