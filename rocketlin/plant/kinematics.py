"""Small-motion kinematics of the generalised coordinates: point Jacobians and axial quadratics.

Every contribution to the plant is written with two linear maps per point ``p`` of the
vehicle (positions relative to the whole-vehicle c.g., body frame, m):

    u(p) = J_u(p) q      displacement, J_u = J_t − [p]× J_θ + Φ(p)          (3 × n)
    r(p) = J_r(p) q      small rotation, J_r = J_θ + Σ(p)                    (3 × n)

with ``J_t``, ``J_θ`` the rigid translation and rotation of the body frame per coordinate, and
``Φ(p)``, ``Σ(p)`` the mass-normalised translation (1/√kg) and rotation (rad/(m·√kg)) mode
shapes at ``p`` placed in the mode columns (modal coordinates in √kg·m). Velocities are the same maps applied to q̇ (first order).

Mode shapes are given at named stations. At a point ``p`` near its station ``s`` (a gimbal, tank
or sensor attached to that node) the node is taken to move rigidly: ``Φ(p) = Φ(s) + Σ(s) × (p −
s)``, ``Σ(p) = Σ(s)``. Where no station is named (the centre of pressure) the shapes are
interpolated linearly in x between the bracketing stations, and transferred rigidly from the end
station outside their range (a lumped approximation, used only for aerodynamic forcing of modes).

Planar models use the components of the plane only (pitch: tx, tz, ry; yaw: tx, ty, rz); the
axial component is kept because rotations of off-axis points produce it (x̂ · (θ × p)).

Axial quadratics. The linearisation is done in the frame that translates with the nominal
acceleration ``a_x`` along the inertial direction X of the undeflected axis. Forces along X (the
pseudo-gravity ``−m a_x`` of every mass, the thrust of every engine) do work through the *second
order* axial displacement of their points of application. For a point that sits at ``a`` in the
body, is displaced by the flexible translation ``u`` (first order), and carries a body offset
``−l x̂`` rotated by the local rotation ``Ω`` (rigid + flex + relative), the body frame itself
rotated by ``θ``, the X coordinate ``X = x̂ᵀ R_θ (a + u + R_Ω(−l x̂))`` has the second-order part

    X₂ = ½ x̂ᵀ[θ]×² a + x̂ · (θ × u) + ½ l |P (θ + Ω)|²,    P = diag(0, 1, 1)

(linear parts are trim, balanced at the nominal state, and dropped). A point mass that slides by
``d`` in a tank turned by ``Ω`` adds ``x̂ · ((θ + Ω) × d)``. Each term is a quadratic form
``X₂ = qᵀ H q`` with ``H`` symmetric, built by the helpers below. Derivation: expand
``R = I + [θ]× + ½[θ]×²`` to second order and use ``x̂ᵀ[a]×[b]× x̂ = −(a × x̂)·(b × x̂)``.
The second-order axial shortening of the elastic body itself (geometric stiffness of the axial
load) is not modelled, as is usual for launch vehicle control models (NASA SP-8036).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..errors import ModelError
from ..vehicle.model import ModeSet

__all__ = [
    "X_HAT",
    "LATERAL",
    "ROTATION_AXIS",
    "cross_matrix",
    "plane_mask",
    "ShapeSampler",
    "point_jacobians",
    "h_rigid_axial",
    "h_rotation_displacement",
    "h_offset",
]

X_HAT = np.array([1.0, 0.0, 0.0])
LATERAL = {"pitch": np.array([0.0, 0.0, -1.0]), "yaw": np.array([0.0, 1.0, 0.0])}
"""Positive lateral direction of each plane in the body frame (pitch: −z, so z_p = −tz)."""
ROTATION_AXIS = {
    "pitch": np.array([0.0, 1.0, 0.0]),
    "yaw": np.array([0.0, 0.0, 1.0]),
    "roll": np.array([1.0, 0.0, 0.0]),
}
"""Body axis of the positive attitude angle of each axis (θ about y, ψ about z, φ about x)."""
_P_LATERAL = np.diag([0.0, 1.0, 1.0])


def cross_matrix(v: np.ndarray) -> np.ndarray:
    """The matrix ``[v]×`` with ``[v]× w = v × w``; ``v`` shape (3,)."""
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def plane_mask(plane: str) -> np.ndarray:
    """Mask (6,) of the mode-shape DOFs (tx, ty, tz, rx, ry, rz) a model of ``plane`` uses."""
    if plane == "pitch":
        return np.array([1.0, 0.0, 1.0, 0.0, 1.0, 0.0])
    if plane == "yaw":
        return np.array([1.0, 1.0, 0.0, 0.0, 0.0, 1.0])
    return np.ones(6)


class ShapeSampler:
    """Selected, plane-masked mode shapes at points of the vehicle.

    Parameters
    ----------
    modes : ModeSet
    indices : sequence of int
        Modes kept, in coordinate order.
    station_positions : Mapping[str, ndarray]
        Station name → position (3,), m, body frame.
    mask : ndarray, shape (6,)
        DOFs kept (see :func:`plane_mask`).
    """

    def __init__(
        self, modes: ModeSet, indices, station_positions: Mapping[str, np.ndarray], mask
    ) -> None:
        self._modes = modes
        self._idx = np.asarray(indices, dtype=int)
        self._pos = station_positions
        self._mask = np.asarray(mask, dtype=float)[:, None]

    @property
    def count(self) -> int:
        """Number of modes kept."""
        return int(self._idx.size)

    def _station(self, station: str, what: str) -> tuple[np.ndarray, np.ndarray]:
        if station not in self._pos:
            raise ModelError(
                f"{what}: station {station!r} has no position in Vehicle.stations "
                f"(have {sorted(self._pos)}); needed to place the mode shapes"
            )
        shape = self._modes.shape(station)[:, self._idx] * self._mask
        return np.asarray(self._pos[station], dtype=float), shape

    def at(
        self, station: str, point: np.ndarray, *, what: str = ""
    ) -> tuple[np.ndarray, np.ndarray]:
        """Translation and rotation shapes (3, k) at ``point`` (m) attached to ``station``."""
        if self.count == 0:
            return np.zeros((3, 0)), np.zeros((3, 0))
        s_pos, shape = self._station(station, what or station)
        phi, sigma = shape[:3], shape[3:]
        offset = np.asarray(point, dtype=float) - s_pos
        return phi - cross_matrix(offset) @ sigma, sigma.copy()

    def along_axis(self, x: float, point: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Shapes (3, k) at ``point`` on the axis at station ``x`` (m).

        Linear interpolation in x of the shapes at the two mode stations that bracket ``x``;
        outside their range, rigid transfer from the end station.
        """
        if self.count == 0:
            return np.zeros((3, 0)), np.zeros((3, 0))
        names = [s for s in self._modes.stations if s in self._pos]
        if not names:
            raise ModelError("no mode station has a position in Vehicle.stations")
        xs = np.array([float(self._pos[s][0]) for s in names])
        order = np.argsort(xs, kind="stable")
        names, xs = [names[i] for i in order], xs[order]
        if x <= xs[0] or x >= xs[-1]:
            return self.at(names[0] if x <= xs[0] else names[-1], point)
        k = int(np.searchsorted(xs, x))
        w = (x - xs[k - 1]) / (xs[k] - xs[k - 1])
        lo = self._station(names[k - 1], "interpolation")[1]
        hi = self._station(names[k], "interpolation")[1]
        shape = (1 - w) * lo + w * hi
        return shape[:3], shape[3:]


def point_jacobians(
    j_t: np.ndarray,
    j_th: np.ndarray,
    mode_cols: np.ndarray,
    phi: np.ndarray,
    sigma: np.ndarray,
    p: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """``J_u`` and ``J_r`` (3, n) of a body point at ``p`` (m, relative to the c.g.)."""
    ju = j_t - cross_matrix(p) @ j_th
    jr = j_th.copy()
    if len(mode_cols):
        ju[:, mode_cols] += phi
        jr[:, mode_cols] += sigma
    return ju, jr


def _sym(a: np.ndarray) -> np.ndarray:
    return 0.5 * (a + a.T)


def h_rigid_axial(j_th: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``H`` of ``½ x̂ᵀ[θ]×² a = ½[(x̂·θ)(θ·a) − |θ|² a_x]`` with ``θ = J_θ q``."""
    a = np.asarray(a, dtype=float)
    inner = _sym(np.outer(X_HAT, a)) - a[0] * np.eye(3)
    return 0.5 * j_th.T @ inner @ j_th


def h_rotation_displacement(j_rot: np.ndarray, j_disp: np.ndarray) -> np.ndarray:
    """``H`` of ``x̂ · (r × u) = −rᵀ [x̂]× u`` with ``r = J_rot q``, ``u = J_disp q``."""
    return _sym(-j_rot.T @ cross_matrix(X_HAT) @ j_disp)


def h_offset(j_rot_total: np.ndarray, length: float) -> np.ndarray:
    """``H`` of ``½ l |P Ω|²`` (a body offset ``−l x̂`` turned by ``Ω = J q``)."""
    return 0.5 * length * j_rot_total.T @ _P_LATERAL @ j_rot_total
