"""Mode tracking across FEM deliveries with the modal assurance criterion (MAC).

A structures group delivers modes at a few flight times. Their order (by frequency) and their
signs are arbitrary from one delivery to the next: modes cross in frequency as propellant
burns, degenerate pitch/yaw pairs come out in either order, and an eigensolver may return any
sign. Interpolating between deliveries (:mod:`rocketlin.vehicle.interpolation`) needs each
*physical* mode followed on its own track with a consistent sign.

**MAC.** For shapes φ_a (delivery a) and φ_b (delivery b) on the points both deliveries share,
with a symmetric positive semi-definite weight W,

    MAC(φ_a, φ_b) = (φ_aᵀ W φ_b)² / ((φ_aᵀ W φ_a)(φ_bᵀ W φ_b))  ∈ [0, 1]

(Allemang & Brown 1982; Allemang, "The modal assurance criterion – twenty years of use and
abuse", Sound and Vibration 37(8), 2003). It is 1 for proportional shapes whatever their scale
or sign, and 0 for W-orthogonal ones. Where the mass is known, W is the mass matrix (the average
of both deliveries' on the shared points): mass-normalised modes of one delivery are then
exactly W-orthogonal, so the cross-MAC separates modes that share a lot of geometry. Without
mass, W = I on the translations and the rotations times a length L chosen from the data,
L = √(Σ|t|² / Σ|r|²) over all the shapes compared, so that both parts weigh alike and the MAC
does not depend on the unit of length.

**Assignment.** The matches between consecutive deliveries are the assignment maximising the
total MAC (:func:`scipy.optimize.linear_sum_assignment`, the Hungarian method), which resolves
crossings and swaps of close modes: each mode goes to the partner whose *shape* it shares, not
the one whose frequency is nearest. Modes of different kinds (bending, hydroelastic slosh of a
tank, :attr:`~rocketlin.vehicle.model.ModeSet.kinds`) never match. A match with MAC below
``min_mac`` is refused (the track ends, a new one starts) and a match whose best rival is within
``ambiguity`` of it is kept but flagged: both emit a :class:`ModeTrackingWarning` naming the
modes and times, and are listed in :attr:`ModeTracks.ambiguities`.

**Degenerate and near-degenerate modes: subspaces.** An axisymmetric vehicle's pitch and yaw
modes come in equal-frequency pairs and a FEM may deliver *any* rotation of such a pair (an
equally valid eigenbasis); near-degenerate modes mix strongly from one delivery to the next.
Modes of one kind whose frequencies lie within ``cluster_tol`` (relative, chained in frequency
order) form a *cluster*. A cluster of one delivery is matched with the equally many modes of the
other whose shapes it captures best, and the match is judged by the principal angles θ_i between
the two W-weighted subspaces (Björck & Golub, Math. Comp. 27, 1973): the *subspace MAC*
mean(cos² θ_i) is 1 for the same subspace in any basis and is compared with ``min_mac``. The
later delivery's basis is then turned onto the earlier one by the orthogonal Procrustes rotation
Q = U Vᵀ of the SVD Φ_bᵀ W Φ_a = U S Vᵀ (Schönemann, Psychometrika 31, 1966), which minimises
‖Φ_a − Φ_b Q‖_W; Q also absorbs signs and swaps inside the cluster. Every match is recorded as a
:class:`ModeGroup` (a single mode is a group of one with Q = ±1) in :attr:`ModeTracks.groups`,
which is what :mod:`rocketlin.vehicle.interpolation` blends.

**Sign.** A track's shape at its first delivery is the reference; at each match the new shape's
sign is chosen so that φ_prevᵀ W φ_new > 0 with φ_prev already sign-corrected, so the sign is
consistent along the whole track.

**Breaks.** Across a configuration change (staging) modes are not the same physical modes;
``breaks`` (flight times) end all tracks there and start new ones without matching.
"""

from __future__ import annotations

import warnings
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from .._frozen import frozen_array, value_object
from ..errors import VehicleDataError
from .model import ModeSet

__all__ = [
    "ModeTrackingWarning",
    "ModeDelivery",
    "TrackingOptions",
    "AmbiguousMatch",
    "ModeGroup",
    "ModeTracks",
    "mac_matrix",
    "track_modes",
    "track_mode_sets",
    "align_mode_set",
]

_TRANSLATIONS = (0, 1, 2)
_ROTATIONS = (3, 4, 5)


class ModeTrackingWarning(UserWarning):
    """A mode match between two deliveries is poor or ambiguous (message names modes and times)."""


@value_object
@dataclass(frozen=True)
class ModeDelivery:
    """Modes of one FEM delivery at one flight time.

    Parameters
    ----------
    t : float
        Flight time, s.
    frequencies : ndarray, shape (n_modes,)
        ω_i, rad/s.
    shapes : ndarray, shape (n_points, 6, n_modes)
        Shapes at the points, DOFs (tx, ty, tz, rx, ry, rz), body frame, SI: translations
        1/√kg, rotations rad/(m·√kg) (the :class:`~rocketlin.vehicle.model.ModeSet` layout).
    points : tuple of hashable, length n_points
        Point identities shared between deliveries: station names, FEM node ids, or node
        stations in m (floats are compared after rounding to 1 nm).
    labels : tuple of str, length n_modes
        Mode names of this delivery (for messages and as track names).
    damping : ndarray, shape (n_modes,), optional
        ζ_i; zeros when not given.
    mass : ndarray, optional
        Weight of the flattened shapes (index ``6·point + dof``): a (6·n_points, 6·n_points)
        mass matrix (kg, kg·m, kg·m² blocks) or an (n_points, 6) array of lumped diagonal
        masses. None: the mass is unknown (unweighted MAC, module docstring).
    kinds : tuple of str, optional
        ``'bending'`` or ``'slosh:<tank>'`` per mode (default all bending).
    source : str
        Where the modes came from (for messages).
    """

    t: float
    frequencies: np.ndarray
    shapes: np.ndarray
    points: tuple[Hashable, ...]
    labels: tuple[str, ...]
    damping: np.ndarray | None = None
    mass: np.ndarray | None = None
    kinds: tuple[str, ...] = ()
    source: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "t", float(self.t))
        object.__setattr__(self, "frequencies", frozen_array(self.frequencies))
        object.__setattr__(self, "shapes", frozen_array(self.shapes))
        object.__setattr__(self, "points", tuple(_point_key(p) for p in self.points))
        object.__setattr__(self, "labels", tuple(str(s) for s in self.labels))
        n = self.frequencies.size
        where = self.source or f"delivery at t = {self.t:g} s"
        if self.frequencies.shape != (n,) or self.shapes.shape != (len(self.points), 6, n):
            raise VehicleDataError(
                f"{where}: need frequencies (n_modes,) rad/s and shapes (n_points="
                f"{len(self.points)}, 6, n_modes={n}); got {self.frequencies.shape} and "
                f"{self.shapes.shape}"
            )
        if len(set(self.points)) != len(self.points):
            raise VehicleDataError(f"{where}: point identities must be distinct")
        if len(self.labels) != n or len(set(self.labels)) != n:
            raise VehicleDataError(f"{where}: need {n} distinct mode labels, got {self.labels}")
        zeta = np.zeros(n) if self.damping is None else np.asarray(self.damping, dtype=float)
        if zeta.shape != (n,):
            raise VehicleDataError(f"{where}: damping must have shape ({n},), got {zeta.shape}")
        object.__setattr__(self, "damping", frozen_array(zeta))
        kinds = tuple(self.kinds) or ("bending",) * n
        if len(kinds) != n:
            raise VehicleDataError(f"{where}: need {n} mode kinds, got {len(kinds)}")
        object.__setattr__(self, "kinds", kinds)
        if self.mass is not None:
            w = np.asarray(self.mass, dtype=float)
            n_dof = 6 * len(self.points)
            if w.shape == (len(self.points), 6):
                w = w.reshape(n_dof)
            elif w.shape != (n_dof, n_dof):
                raise VehicleDataError(
                    f"{where}: mass must be a ({n_dof}, {n_dof}) matrix over the flattened shapes"
                    f" (index 6·point + dof) or ({len(self.points)}, 6) lumped masses; got {w.shape}"
                )
            object.__setattr__(self, "mass", frozen_array(w))

    @property
    def count(self) -> int:
        """Number of modes."""
        return int(self.frequencies.size)

    @classmethod
    def from_mode_set(
        cls, t: float, mode_set: ModeSet, *, mass: np.ndarray | None = None
    ) -> ModeDelivery:
        """A delivery from a vehicle :class:`ModeSet` sampled at named stations."""
        return cls(
            t=t,
            frequencies=mode_set.frequencies,
            shapes=mode_set.shapes,
            points=mode_set.stations,
            labels=mode_set.labels,
            damping=mode_set.damping,
            mass=mass,
            kinds=mode_set.kinds,
            source=mode_set.source,
        )

    @classmethod
    def from_node_shapes(
        cls,
        t: float,
        points: Sequence[Hashable],
        node_shapes: np.ndarray,
        frequencies: np.ndarray,
        *,
        labels: Sequence[str] | None = None,
        damping: np.ndarray | None = None,
        mass: np.ndarray | None = None,
        kinds: Sequence[str] = (),
        source: str = "",
    ) -> ModeDelivery:
        """A delivery from node eigenvectors in the (n_modes, n_nodes, 6) layout.

        That is the layout of pyNastran's ``get_phi`` and of
        :class:`rocketlin.structures.BeamModes`; labels default to ``mode1 …``.
        """
        phi = np.asarray(node_shapes, dtype=float)
        if phi.ndim != 3 or phi.shape[2] != 6:
            raise VehicleDataError(
                f"{source or 'node shapes'}: expected shape (n_modes, n_nodes, 6), got {phi.shape}"
            )
        n = phi.shape[0]
        return cls(
            t=t,
            frequencies=frequencies,
            shapes=np.transpose(phi, (1, 2, 0)),
            points=tuple(points),
            labels=tuple(labels) if labels is not None else tuple(f"mode{i + 1}" for i in range(n)),
            damping=damping,
            mass=mass,
            kinds=tuple(kinds),
            source=source,
        )


@value_object
@dataclass(frozen=True, kw_only=True)
class TrackingOptions:
    """Options of :func:`track_modes`.

    Parameters
    ----------
    min_mac : float
        A match needs at least this MAC; below it the track ends and a new one starts; dimensionless.
    ambiguity : float
        A match whose best rival (another mode of either delivery) has a MAC within this of it (dimensionless)
        is flagged as ambiguous.
    breaks : tuple of float
        Flight times (s) of configuration changes: no matching across them.
    cluster_tol : float
        Relative frequency tolerance of a cluster of (near-)degenerate modes, matched as a
        subspace (module docstring); 0 turns subspace matching off.
    warn : bool
        Emit :class:`ModeTrackingWarning` for poor and ambiguous matches (they are recorded in
        :attr:`ModeTracks.ambiguities` either way).
    """

    min_mac: float = 0.6
    ambiguity: float = 0.15
    breaks: tuple[float, ...] = ()
    cluster_tol: float = 0.02
    warn: bool = True

    def __post_init__(self) -> None:
        if not 0.0 < self.min_mac <= 1.0:
            raise VehicleDataError(f"TrackingOptions.min_mac must be in (0, 1], got {self.min_mac}")
        if not 0.0 <= self.ambiguity < 1.0:
            raise VehicleDataError(
                f"TrackingOptions.ambiguity must be in [0, 1), got {self.ambiguity}"
            )
        if not 0.0 <= self.cluster_tol < 1.0:
            raise VehicleDataError(
                f"TrackingOptions.cluster_tol must be in [0, 1), got {self.cluster_tol}"
            )
        object.__setattr__(self, "breaks", tuple(float(b) for b in self.breaks))


@dataclass(frozen=True)
class AmbiguousMatch:
    """A poor or ambiguous match between deliveries at ``t_from`` and ``t_to`` (s).

    ``mode`` (a label of the earlier delivery) went to ``matched`` (later delivery) with MAC
    ``matched_mac``; ``rival`` is the competing mode (of either delivery) with MAC ``rival_mac``
    (empty and NaN when the match was refused as poor). ``reason``: ``'ambiguous'`` or ``'poor'``.
    """

    t_from: float
    t_to: float
    mode: str
    matched: str
    matched_mac: float
    rival: str
    rival_mac: float
    reason: str

    @property
    def message(self) -> str:
        """One readable sentence."""
        span = f"between t = {self.t_from:g} s and t = {self.t_to:g} s"
        if self.reason == "poor":
            return (
                f"mode {self.mode!r} {span}: best match {self.matched!r} has MAC "
                f"{self.matched_mac:.3f} below the threshold; its track ends and "
                f"{self.matched!r} starts a new one"
            )
        return (
            f"ambiguous match {span}: {self.mode!r} → {self.matched!r} (MAC "
            f"{self.matched_mac:.3f}), but {self.rival!r} competes with MAC {self.rival_mac:.3f}"
        )

    def to_dict(self) -> dict:
        """Plain-Python form."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__} | {"message": self.message}


@value_object
@dataclass(frozen=True)
class ModeGroup:
    """Modes of two consecutive deliveries matched as one subspace (module docstring).

    Attributes
    ----------
    modes_a : tuple of int
        Mode indices in the earlier delivery, in the group's column order.
    modes_b : tuple of int
        Mode indices in the later delivery (as many).
    rotation : ndarray, shape (n, n)
        Orthogonal Q with Φ_b[:, modes_b] @ Q ≈ Φ_a[:, modes_a] (signs and swaps included).
    mac : float
        Subspace MAC, mean cos² of the principal angles (the MAC for a group of one); dimensionless.
    tracks : tuple of int
        Track of each column.
    """

    modes_a: tuple[int, ...]
    modes_b: tuple[int, ...]
    rotation: np.ndarray
    mac: float
    tracks: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "modes_a", tuple(int(i) for i in self.modes_a))
        object.__setattr__(self, "modes_b", tuple(int(i) for i in self.modes_b))
        object.__setattr__(self, "rotation", frozen_array(self.rotation))
        object.__setattr__(self, "tracks", tuple(int(i) for i in self.tracks))

    @property
    def size(self) -> int:
        """Number of modes on each side."""
        return len(self.modes_a)

    def to_dict(self) -> dict:
        """Plain-Python form."""
        return {
            "modes_a": list(self.modes_a),
            "modes_b": list(self.modes_b),
            "rotation": self.rotation.tolist(),
            "mac": self.mac,
            "tracks": list(self.tracks),
        }


@value_object
@dataclass(frozen=True)
class ModeTracks:
    """Physical modes followed across deliveries.

    Attributes
    ----------
    times : ndarray, shape (n_deliveries,)
        Delivery times, s.
    labels : tuple of str, length n_tracks
        Track names, unique within a segment: the label its modes carry in most of the
        deliveries along it (ties: the earliest), tracks carried by more deliveries choosing
        first; a track whose labels are all taken gets its first label with a ``~n`` suffix.
        So a mode that every delivery of an interval calls ``bend7`` is ``bend7`` between
        them, even when a poorly matched earlier delivery called it otherwise.
    index : ndarray of int, shape (n_deliveries, n_tracks)
        Mode index of the track in each delivery, −1 where the track is absent.
    sign : ndarray, shape (n_deliveries, n_tracks)
        ±1: multiply the delivery's shape by it to get the track-consistent shape; 0 if absent.
    frequencies : ndarray, shape (n_deliveries, n_tracks)
        ω of the track at each delivery, rad/s (NaN where absent).
    mac : ndarray, shape (n_deliveries, n_tracks)
        MAC of the track's mode with its mode at the previous delivery (NaN at the first).
    mac_matrices : tuple of ndarray
        For each consecutive pair (k, k+1), the (n_k, n_{k+1}) MAC matrix in the deliveries'
        own mode order (shape (0, 0) across a break).
    weighting : tuple of str
        ``'mass'``, ``'unweighted'`` or ``'break'`` for each consecutive pair.
    segments : tuple of (int, int)
        First and last delivery index of each segment between breaks.
    ambiguities : tuple of AmbiguousMatch
    delivery_labels : tuple of tuple of str
        The deliveries' own mode labels.
    groups : tuple of tuple of ModeGroup
        For each consecutive pair (k, k+1), its matches (empty across a break). A mode of
        either delivery in no group is *unmatched* (:meth:`unmatched`).
    """

    times: np.ndarray
    labels: tuple[str, ...]
    index: np.ndarray
    sign: np.ndarray
    frequencies: np.ndarray
    mac: np.ndarray
    mac_matrices: tuple[np.ndarray, ...]
    weighting: tuple[str, ...]
    segments: tuple[tuple[int, int], ...]
    ambiguities: tuple[AmbiguousMatch, ...] = ()
    delivery_labels: tuple[tuple[str, ...], ...] = field(default=())
    groups: tuple[tuple[ModeGroup, ...], ...] = field(default=())

    def __post_init__(self) -> None:
        for name in ("times", "sign", "frequencies", "mac"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "index", frozen_array(self.index, dtype=int))
        object.__setattr__(self, "mac_matrices", tuple(frozen_array(m) for m in self.mac_matrices))

    @property
    def count(self) -> int:
        """Number of tracks."""
        return len(self.labels)

    def present(self, k: int) -> np.ndarray:
        """Track indices present at delivery ``k``, ordered by their frequency there."""
        idx = np.flatnonzero(self.index[k] >= 0)
        return idx[np.argsort(self.frequencies[k, idx], kind="stable")]

    def segment_of(self, k: int) -> int:
        """Index of the segment holding delivery ``k``."""
        for s, (a, b) in enumerate(self.segments):
            if a <= k <= b:
                return s
        raise VehicleDataError(f"delivery index {k} is outside 0…{self.times.size - 1}")

    def unmatched(self, k: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """Mode indices of deliveries ``k`` and ``k + 1`` that no group of that pair holds."""
        groups = self.groups[k]
        in_a = {i for g in groups for i in g.modes_a}
        in_b = {j for g in groups for j in g.modes_b}
        n_a = int(np.count_nonzero(self.index[k] >= 0))
        n_b = int(np.count_nonzero(self.index[k + 1] >= 0))
        return (
            tuple(i for i in range(n_a) if i not in in_a),
            tuple(j for j in range(n_b) if j not in in_b),
        )

    def track_label(self, k: int, mode: int) -> str:
        """Track name of mode ``mode`` of delivery ``k``."""
        hit = np.flatnonzero(self.index[k] == mode)
        if hit.size == 0:
            raise VehicleDataError(f"mode {mode} of delivery {k} is on no track")
        return self.labels[int(hit[0])]

    def to_dict(self) -> dict:
        """Plain-Python form (JSON-ready; NaN kept as float)."""
        return {
            "times": self.times.tolist(),
            "labels": list(self.labels),
            "index": self.index.tolist(),
            "sign": self.sign.tolist(),
            "frequencies": self.frequencies.tolist(),
            "mac": self.mac.tolist(),
            "mac_matrices": [m.tolist() for m in self.mac_matrices],
            "weighting": list(self.weighting),
            "segments": [list(s) for s in self.segments],
            "ambiguities": [a.to_dict() for a in self.ambiguities],
            "groups": [[g.to_dict() for g in pair] for pair in self.groups],
        }


# ------------------------------------------------------------------------------------ MAC
def mac_matrix(a: np.ndarray, b: np.ndarray, *, weight: np.ndarray | None = None) -> np.ndarray:
    """MAC between the columns of ``a`` and ``b`` (module docstring).

    Parameters
    ----------
    a : ndarray, shape (n_dof, n_a)
    b : ndarray, shape (n_dof, n_b)
        Shapes on the same degrees of freedom.
    weight : ndarray, shape (n_dof,) or (n_dof, n_dof), optional
        Diagonal or full symmetric weight W (a mass matrix); identity when None.

    Returns
    -------
    ndarray, shape (n_a, n_b)
        Values in [0, 1]; 0 where a shape has zero weighted norm.
    """
    cross, na, nb = _products(np.asarray(a, float), np.asarray(b, float), weight)
    return _mac_from(cross, na, nb)


def _products(a, b, weight):
    if a.ndim != 2 or b.ndim != 2 or a.shape[0] != b.shape[0]:
        raise VehicleDataError(
            f"mac_matrix: shapes must be (n_dof, n_modes) arrays on the same DOFs; got {a.shape}"
            f" and {b.shape}"
        )
    if weight is None:
        wa, wb = a, b
    else:
        w = np.asarray(weight, dtype=float)
        if w.ndim == 1 and w.shape == (a.shape[0],):
            wa, wb = w[:, None] * a, w[:, None] * b
        elif w.shape == (a.shape[0], a.shape[0]):
            wa, wb = w @ a, w @ b
        else:
            raise VehicleDataError(
                f"mac_matrix: weight must have shape ({a.shape[0]},) or ({a.shape[0]}, "
                f"{a.shape[0]}); got {w.shape}"
            )
    cross = a.T @ wb
    na = np.einsum("ij,ij->j", a, wa)
    nb = np.einsum("ij,ij->j", b, wb)
    return cross, na, nb


def _mac_from(cross, na, nb):
    den = np.outer(na, nb)
    with np.errstate(divide="ignore", invalid="ignore"):
        mac = np.where(den > 0.0, cross**2 / np.where(den > 0.0, den, 1.0), 0.0)
    return np.clip(mac, 0.0, 1.0)


# ------------------------------------------------------------------------------------ tracking
def track_modes(
    deliveries: Sequence[ModeDelivery], *, options: TrackingOptions | None = None
) -> ModeTracks:
    """Follow each physical mode across ``deliveries`` (module docstring).

    Parameters
    ----------
    deliveries : sequence of ModeDelivery
        At strictly increasing flight times.
    options : TrackingOptions, optional

    Returns
    -------
    ModeTracks

    Raises
    ------
    VehicleDataError
        No deliveries, times not increasing, or two consecutive deliveries (within a segment)
        with no point in common.
    """
    opts = options or TrackingOptions()
    dels = list(deliveries)
    if not dels:
        raise VehicleDataError("track_modes: need at least one delivery")
    times = np.array([d.t for d in dels])
    if np.any(np.diff(times) <= 0.0):
        raise VehicleDataError(f"track_modes: delivery times must increase; got {times.tolist()} s")
    n_del = len(dels)
    # per track: label, {k: (mode index, sign, mac)}
    tracks: list[tuple[str, dict[int, tuple[int, float, float]]]] = []
    owner: list[np.ndarray] = []  # per delivery: track of each mode (−1 = none yet)
    macs, weighting, ambiguities = [], [], []
    segments, seg_start = [], 0

    def start_track(k: int, j: int, taken: set[str]) -> None:
        label = _unique(dels[k].labels[j], taken)
        taken.add(label)
        tracks.append((label, {k: (j, 1.0, np.nan)}))
        owner[k][j] = len(tracks) - 1

    pair_groups: list[tuple[ModeGroup, ...]] = []
    for k, d in enumerate(dels):
        owner.append(np.full(d.count, -1))
        if k == 0 or _break_between(opts.breaks, times[k - 1], times[k]):
            if k > 0:
                segments.append((seg_start, k - 1))
                macs.append(np.zeros((0, 0)))
                weighting.append("break")
                pair_groups.append(())
            seg_start = k
            taken: set[str] = set()
            for j in range(d.count):
                start_track(k, j, taken)
            continue
        prev = dels[k - 1]
        sa, sb, w, weighted = _shared_shapes(prev, d)
        cross, na, nb = _products(sa, sb, w)
        mac = _mac_from(cross, na, nb)
        macs.append(mac)
        weighting.append("mass" if weighted else "unweighted")
        score = mac * _same_kind(prev.kinds, d.kinds)
        groups: list[ModeGroup] = []
        # (near-)degenerate clusters first, as subspaces
        for modes_a, modes_b, smac in _subspace_matches(prev, d, sa, sb, w, score, opts):
            groups.append(ModeGroup(modes_a, modes_b, _procrustes(sa, sb, w, modes_a, modes_b),
                                    smac))  # fmt: skip
        used_a = {i for g in groups for i in g.modes_a}
        used_b = {j for g in groups for j in g.modes_b}
        free_a = np.array([i for i in range(prev.count) if i not in used_a], dtype=int)
        free_b = np.array([j for j in range(d.count) if j not in used_b], dtype=int)
        rest = np.zeros_like(score)
        rest[np.ix_(free_a, free_b)] = score[np.ix_(free_a, free_b)]
        rows, cols = linear_sum_assignment(rest[np.ix_(free_a, free_b)], maximize=True)
        for i, j in zip(free_a[rows], free_b[cols], strict=True):
            value = float(rest[i, j])
            if value < opts.min_mac:
                ambiguities.append(
                    AmbiguousMatch(
                        prev.t, d.t, prev.labels[i], d.labels[j], value, "", np.nan, "poor"
                    )
                )
                continue
            rival, rival_mac = _best_rival(rest, i, j, prev.labels, d.labels)
            if rival_mac >= value - opts.ambiguity:
                ambiguities.append(
                    AmbiguousMatch(
                        prev.t,
                        d.t,
                        prev.labels[i],
                        d.labels[j],
                        value,
                        rival,
                        rival_mac,
                        "ambiguous",
                    )
                )
            sgn = 1.0 if cross[i, j] >= 0.0 else -1.0
            groups.append(ModeGroup((i,), (j,), np.array([[sgn]]), value))
        # continue the tracks: within a group, column c (mode modes_a[c]) goes on with the
        # later mode that carries most of the rotated column (unique by assignment)
        final = []
        for g in groups:
            q = np.asarray(g.rotation)
            r_idx, c_idx = linear_sum_assignment(np.abs(q), maximize=True)
            trs = []
            for r, c in sorted(zip(r_idx, c_idx, strict=True), key=lambda rc: rc[1]):
                i, j = g.modes_a[c], g.modes_b[r]
                tr = int(owner[k - 1][i])
                prev_sign = tracks[tr][1][k - 1][1]
                s = prev_sign * (1.0 if q[r, c] >= 0.0 else -1.0)
                if g.size > 1:  # MAC of the mode with the rotated column it continues
                    col = sb[:, list(g.modes_b)] @ q[:, c]
                    c_ab, n_a, n_b = _products(sa[:, [i]], col[:, None], w)
                    value = float(_mac_from(c_ab, n_a, n_b)[0, 0])
                else:
                    value = g.mac
                tracks[tr][1][k] = (int(j), s, value)
                owner[k][j] = tr
                trs.append(tr)
            final.append(ModeGroup(g.modes_a, g.modes_b, g.rotation, g.mac, tuple(trs)))
        pair_groups.append(tuple(final))
        for j in np.flatnonzero(owner[k] < 0):
            start_track(k, int(j), taken)
    segments.append((seg_start, n_del - 1))

    if opts.warn:
        for amb in ambiguities:
            warnings.warn(amb.message, ModeTrackingWarning, stacklevel=2)
    n_tr = len(tracks)
    index = np.full((n_del, n_tr), -1, dtype=int)
    sign = np.zeros((n_del, n_tr))
    freq = np.full((n_del, n_tr), np.nan)
    mac_tr = np.full((n_del, n_tr), np.nan)
    for t_i, (_label, hits) in enumerate(tracks):
        for k, (j, s, m) in hits.items():
            index[k, t_i], sign[k, t_i], mac_tr[k, t_i] = j, s, m
            freq[k, t_i] = dels[k].frequencies[j]
    return ModeTracks(
        times=times,
        labels=_track_names(tracks, dels, segments),
        index=index,
        sign=sign,
        frequencies=freq,
        mac=mac_tr,
        mac_matrices=tuple(macs),
        weighting=tuple(weighting),
        segments=tuple(segments),
        ambiguities=tuple(ambiguities),
        delivery_labels=tuple(d.labels for d in dels),
        groups=tuple(pair_groups),
    )


def track_mode_sets(
    times: Sequence[float],
    mode_sets: Sequence[ModeSet],
    *,
    masses: Sequence[np.ndarray | None] | None = None,
    options: TrackingOptions | None = None,
) -> ModeTracks:
    """:func:`track_modes` on station-sampled :class:`ModeSet` objects at ``times`` (s)."""
    if len(times) != len(mode_sets):
        raise VehicleDataError(
            f"track_mode_sets: {len(times)} times for {len(mode_sets)} mode sets"
        )
    masses = list(masses) if masses is not None else [None] * len(mode_sets)
    dels = [
        ModeDelivery.from_mode_set(t, ms, mass=m)
        for t, ms, m in zip(times, mode_sets, masses, strict=True)
    ]
    return track_modes(dels, options=options)


def align_mode_set(
    mode_set: ModeSet, tracks: ModeTracks, k: int, *, track_indices: Sequence[int] | None = None
) -> ModeSet:
    """The modes of delivery ``k`` in track order, sign-corrected and named after their tracks.

    Parameters
    ----------
    mode_set : ModeSet
        The modes that delivery ``k`` of ``tracks`` was made from (same mode order).
    tracks : ModeTracks
    k : int
        Delivery index.
    track_indices : sequence of int, optional
        Tracks to keep, in this order (all present ones by frequency when None); each must be
        present at ``k``.
    """
    idx = tracks.present(k) if track_indices is None else np.asarray(track_indices, dtype=int)
    modes = tracks.index[k, idx]
    if np.any(modes < 0):
        missing = [tracks.labels[i] for i, m in zip(idx, modes, strict=True) if m < 0]
        raise VehicleDataError(f"tracks {missing} are not present at t = {tracks.times[k]:g} s")
    if modes.size and modes.max() >= mode_set.count:
        raise VehicleDataError(
            f"{mode_set.source}: mode set has {mode_set.count} modes; the tracks refer to mode "
            f"{int(modes.max())} (were the tracks made from these modes?)"
        )
    signs = tracks.sign[k, idx]
    return ModeSet(
        frequencies=mode_set.frequencies[modes],
        damping=mode_set.damping[modes],
        stations=mode_set.stations,
        shapes=mode_set.shapes[:, :, modes] * signs[None, None, :],
        labels=tuple(tracks.labels[i] for i in idx),
        body=mode_set.body,
        source=mode_set.source,
        kinds=tuple(mode_set.kinds[m] for m in modes),
    )


# ------------------------------------------------------------------------------------ helpers
def _point_key(p: Hashable) -> Hashable:
    if isinstance(p, float | np.floating):
        return round(float(p), 9)
    if isinstance(p, np.integer):
        return int(p)
    return p


def _break_between(breaks: tuple[float, ...], t0: float, t1: float) -> bool:
    return any(t0 < b <= t1 for b in breaks)


def _track_names(tracks, dels, segments) -> tuple[str, ...]:
    """Names of the tracks (ModeTracks.labels): per segment, the most common delivery label
    along each track, tracks with the most deliveries first (see ModeTracks)."""
    names: list[str | None] = [None] * len(tracks)
    for lo, hi in segments:
        members = [t for t, (_l, hits) in enumerate(tracks) if lo <= min(hits) <= hi]
        votes = {}
        for t in members:
            count: dict[str, int] = {}
            for k in sorted(tracks[t][1]):
                lab = dels[k].labels[tracks[t][1][k][0]]
                count[lab] = count.get(lab, 0) + 1
            # most deliveries first; ties keep the earliest label (dicts keep insertion order)
            votes[t] = sorted(count.items(), key=lambda kv: -kv[1])
        taken: set[str] = set()
        order = sorted(members, key=lambda t: (-votes[t][0][1], min(tracks[t][1]), t))
        for t in order:
            free = [lab for lab, _n in votes[t] if lab not in taken]
            name = free[0] if free else _unique(votes[t][0][0], taken)
            taken.add(name)
            names[t] = name
    return tuple(str(n) for n in names)


def _unique(label: str, taken: set[str]) -> str:
    if label not in taken:
        return label
    k = 2
    while f"{label}~{k}" in taken:
        k += 1
    return f"{label}~{k}"


def _same_kind(a: tuple[str, ...], b: tuple[str, ...]) -> np.ndarray:
    return np.array([[ka == kb for kb in b] for ka in a], dtype=float).reshape(len(a), len(b))


def _best_rival(score, i, j, labels_a, labels_b) -> tuple[str, float]:
    row = score[i].copy()
    row[j] = -1.0
    col = score[:, j].copy()
    col[i] = -1.0
    best_row = int(np.argmax(row)) if row.size > 1 else -1
    best_col = int(np.argmax(col)) if col.size > 1 else -1
    r = row[best_row] if best_row >= 0 else -1.0
    c = col[best_col] if best_col >= 0 else -1.0
    if r < 0 and c < 0:
        return "", -np.inf
    if r >= c:
        return labels_b[best_row], float(r)
    return labels_a[best_col], float(c)


def _shared(a: ModeDelivery, b: ModeDelivery) -> tuple[np.ndarray, np.ndarray]:
    pos_b = {p: i for i, p in enumerate(b.points)}
    ia = [i for i, p in enumerate(a.points) if p in pos_b]
    ib = [pos_b[a.points[i]] for i in ia]
    return np.array(ia, dtype=int), np.array(ib, dtype=int)


def _dof_index(points: np.ndarray) -> np.ndarray:
    return (6 * points[:, None] + np.arange(6)[None, :]).reshape(-1)


def _restricted_weight(d: ModeDelivery, points: np.ndarray) -> np.ndarray | None:
    if d.mass is None:
        return None
    dof = _dof_index(points)
    if d.mass.ndim == 1:
        return np.asarray(d.mass[dof])
    return np.asarray(d.mass[np.ix_(dof, dof)])


def _shared_shapes(a: ModeDelivery, b: ModeDelivery):
    """Shapes of both deliveries on their shared points, (n_dof, n) each, the MAC weight and
    whether it is a mass weight (module docstring)."""
    ia, ib = _shared(a, b)
    if ia.size == 0:
        raise VehicleDataError(
            f"deliveries at t = {a.t:g} s and t = {b.t:g} s share no point "
            f"({len(a.points)} and {len(b.points)} points): cannot compare their modes; "
            "declare a break (TrackingOptions.breaks) at a configuration change"
        )
    sa = np.asarray(a.shapes[ia]).reshape(-1, a.count)  # (6·n_shared, n_a)
    sb = np.asarray(b.shapes[ib]).reshape(-1, b.count)
    wa, wb = _restricted_weight(a, ia), _restricted_weight(b, ib)
    if wa is not None or wb is not None:
        if wa is None:
            w = wb
        elif wb is None:
            w = wa
        elif wa.ndim == wb.ndim:
            w = 0.5 * (wa + wb)
        else:
            w = 0.5 * (_as_matrix(wa) + _as_matrix(wb))
        return sa, sb, w, True
    n_pts = ia.size
    ta = sa.reshape(n_pts, 6, -1)
    tb = sb.reshape(n_pts, 6, -1)
    t_energy = np.sum(ta[:, _TRANSLATIONS] ** 2) + np.sum(tb[:, _TRANSLATIONS] ** 2)
    r_energy = np.sum(ta[:, _ROTATIONS] ** 2) + np.sum(tb[:, _ROTATIONS] ** 2)
    length = np.sqrt(t_energy / r_energy) if r_energy > 0 and t_energy > 0 else 1.0
    w = np.tile(np.array([1.0, 1.0, 1.0, length**2, length**2, length**2]), n_pts)
    return sa, sb, w, False


def _wdot(x: np.ndarray, y: np.ndarray, w: np.ndarray) -> np.ndarray:
    """xᵀ W y for a diagonal (vector) or full weight."""
    return x.T @ (w[:, None] * y if w.ndim == 1 else w @ y)


def _orthonormal(x: np.ndarray, w: np.ndarray) -> np.ndarray | None:
    """A W-orthonormal basis of span(x) (None when x is rank deficient on these points)."""
    e, u = np.linalg.eigh(_wdot(x, x, w))
    if e.size == 0 or e.min() <= 1e-10 * max(e.max(), 0.0) or e.max() <= 0.0:
        return None
    return x @ (u / np.sqrt(e))


def _clusters(d: ModeDelivery, tol: float) -> list[list[int]]:
    """Modes of one kind within ``tol`` (relative, chained by frequency) of each other, ≥ 2."""
    out = []
    if tol <= 0.0:
        return out
    for kind in dict.fromkeys(d.kinds):
        idx = [i for i in np.argsort(d.frequencies, kind="stable") if d.kinds[i] == kind]
        run = idx[:1]
        for i in idx[1:]:
            f0, f1 = d.frequencies[run[-1]], d.frequencies[i]
            if abs(f1 - f0) <= tol * max(abs(f0), abs(f1), 1e-300):
                run.append(i)
            else:
                if len(run) > 1:
                    out.append([int(x) for x in run])
                run = [i]
        if len(run) > 1:
            out.append([int(x) for x in run])
    return out


def _subspace_mac(xa: np.ndarray, xb: np.ndarray, w: np.ndarray) -> float:
    """Mean cos² of the principal angles between span(xa) and span(xb) (equal dimensions)."""
    oa, ob = _orthonormal(xa, w), _orthonormal(xb, w)
    if oa is None or ob is None:
        return 0.0
    sv = np.linalg.svd(_wdot(oa, ob, w), compute_uv=False)
    return float(np.mean(np.clip(sv, 0.0, 1.0) ** 2))


def _captured(basis: np.ndarray, x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Fraction of each column of x (W-norm²) inside span(basis)."""
    ob = _orthonormal(basis, w)
    if ob is None:
        return np.zeros(x.shape[1])
    num = np.sum(_wdot(ob, x, w) ** 2, axis=0)
    den = np.einsum("ij,ij->j", x, w[:, None] * x if w.ndim == 1 else w @ x)
    return np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), 0.0)


def _subspace_matches(prev, d, sa, sb, w, score, opts):
    """(modes_a, modes_b, subspace MAC) of the clusters of either delivery (module docstring)."""
    candidates = []
    kinds_a, kinds_b = prev.kinds, d.kinds
    for side, clusters in (("b", _clusters(d, opts.cluster_tol)),
                           ("a", _clusters(prev, opts.cluster_tol))):  # fmt: skip
        for cl in clusters:
            kind = (kinds_b if side == "b" else kinds_a)[cl[0]]
            own = (sb if side == "b" else sa)[:, cl]
            other = sa if side == "b" else sb
            other_kinds = kinds_a if side == "b" else kinds_b
            pool = [i for i in range(other.shape[1]) if other_kinds[i] == kind]
            if len(pool) < len(cl):
                continue
            frac = _captured(own, other[:, pool], w)
            pick = sorted(int(pool[i]) for i in np.argsort(-frac, kind="stable")[: len(cl)])
            pair = (pick, cl) if side == "b" else (cl, pick)
            smac = _subspace_mac(sa[:, pair[0]], sb[:, pair[1]], w)
            if smac >= opts.min_mac:
                candidates.append((smac, tuple(pair[0]), tuple(pair[1])))
    out, used_a, used_b = [], set(), set()
    for smac, ma, mb in sorted(candidates, key=lambda c: -c[0]):
        if used_a.isdisjoint(ma) and used_b.isdisjoint(mb):
            out.append((ma, mb, smac))
            used_a.update(ma)
            used_b.update(mb)
    return out


def _procrustes(sa, sb, w, modes_a, modes_b) -> np.ndarray:
    """Orthogonal Q minimising ‖Φ_a − Φ_b Q‖_W over the group's columns."""
    m = _wdot(sb[:, list(modes_b)], sa[:, list(modes_a)], w)
    u, _, vt = np.linalg.svd(m)
    return u @ vt


def _as_matrix(w: np.ndarray) -> np.ndarray:
    return np.diag(w) if w.ndim == 1 else w
