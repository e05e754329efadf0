r"""Inertia, pseudo-gravity and elastic terms: the elastic body and the bodies attached to it.

Kinetic energy (Lagrange; Barrows & Orr 2021, ch. 2). The vehicle is the elastic body the mode
data describe plus *attached bodies*: each slosh mass (a particle) and each steering engine (a
rigid body hinged at its gimbal). Fixed engines and engines not firing at the slice are structure
(vehicles/README.md): their mass is part of the FEM body whatever ``FEMBody`` says. With the velocity ``v = J_v q̇`` of an attached
body's c.g. and its angular velocity ``ω = J_ω q̇``,

    J_ω = J_r(a) + J_β,     J_v = J_u(a) + J_d − [o]× J_ω,     o = −l x̂

(``a`` the gimbal, hinge or tank point, ``l`` the c.g. offset aft of it — l_e for an engine, the
pendulum length L_p for a pendulum bob, 0 for a spring-mass — ``J_β`` its rotation relative to
the body, ``J_d`` its translation relative to the tank). Its kinetic energy is
``½ q̇ᵀ (m J_vᵀJ_v + J_ωᵀ I_c J_ω) q̇``. The elastic body with free-free, mass-normalised modes has
``T_b = ½ m_b |ṫ + θ̇ × p_b|² + ½ θ̇ᵀ I_b θ̇ + ½ Σ q̇_i²`` — rigid and elastic motions are
orthogonal (mean axes) — with ``m_b, p_b, I_b`` the rigid properties of the body the FEM models.

One builder serves the integrated and the reduced body:

    M = M_rigid(body) + I_modes + Σ_j M_j(true) − Σ_{j in FEM} M_j(locked)

where "locked" sets the relative coordinates of ``j`` to zero. In the **reduced** body ``j`` is
not in the FEM: the body properties are the whole-vehicle ones less ``j``
(:mod:`rocketlin.plant.mass_properties`) and ``j`` is added back whole. In the **integrated**
body the FEM, and so its mode shapes, already contain ``j`` locked: subtracting its locked energy
and adding its true energy leaves the relative coordinates coupled to the rigid and elastic ones
through the mass matrix, ``m_j J_v,lockedᵀ J_d`` and so on. That matrix is not guaranteed
positive definite when many modes are retained (book, sec. 2.6); :class:`PlantModel` checks it.
Small check (planar, engine ``m_e, l_e, I_eg`` at ``x_g = −l_c``): the rigid coupling is
``M_zδ = S_e``, ``M_θδ = −(I_eg + S_e l_c)`` and the modal one ``M_qδ = S_e φ(x_g) − I_eg σ(x_g)``,
i.e. the forces ``−S_e δ̈`` and moments ``(I_eg + S_e l_c) δ̈`` of docs/theory/plant.md.

Pseudo-gravity. In the frame that follows the nominal acceleration ``a_x`` every mass ``m`` feels
``−m a_x X̂``; its potential ``a_x m X₂`` with ``X₂`` the second-order axial position of its c.g.
(:mod:`rocketlin.plant.kinematics`) gives the stiffness ``K = 2 a_x m H``. For a spring-mass this is
the restoring term ``m_s a_x (θ + Σσ_i q_i)`` on the slosh coordinate; for a pendulum the
restoring stiffness ``m_s a_x L_p`` (so ω² = a_x / L_p) and its couplings; for an engine the
moment ``a_x S_e δ`` of its offset c.g. (which adds ``a_x S_e`` to ``T_c l_c`` in the tail-wags-dog
numerator). Body particles (including parts locked into the FEM) count only their rigid and
lateral-displacement terms; the body's own axial shortening is neglected (see kinematics).

Elastic and dissipative terms: modes ``ω_i²`` and ``2 ζ_i ω_i`` per unit modal mass; spring-mass
``k = m_s ω_s²``, ``c = 2 ζ_s m_s ω_s``; pendulum ``c = 2 ζ_s ω_s m_s L_p²`` on its angle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..vehicle.model import TimeSlice, Vehicle
from .kinematics import (
    LATERAL,
    ROTATION_AXIS,
    X_HAT,
    cross_matrix,
    h_offset,
    h_rigid_axial,
    h_rotation_displacement,
)
from .layout import Layout
from .mass_properties import RigidPart, remove_parts
from .mixing import steering_engines

__all__ = [
    "AttachedBody",
    "attached_bodies",
    "body_part",
    "inertia_matrix",
    "axial_stiffness",
    "elastic_terms",
]

_PENDULUM_RTOL = 1e-3


@dataclass(frozen=True)
class AttachedBody:
    """A slosh mass or an engine attached to the elastic body (internal to the builder).

    ``position`` is the attachment point (tank point, pendulum hinge or gimbal), m, body frame;
    ``length`` the c.g. offset aft of it, m; ``inertia`` (3, 3) kg·m² about the c.g.;
    ``j_trans`` / ``j_rot`` (3, n) its translation / rotation relative to the body per coordinate.
    """

    name: str
    kind: str
    mass: float
    station: str
    position: np.ndarray
    length: float
    inertia: np.ndarray
    j_trans: np.ndarray
    j_rot: np.ndarray
    in_fem: bool

    @property
    def cg(self) -> np.ndarray:
        """C.g. position (3,), m, body frame (at rest)."""
        return self.position - self.length * X_HAT

    def part(self) -> RigidPart:
        """Its rigid properties (for removing it from the whole vehicle)."""
        return RigidPart(self.name, self.mass, self.cg, self.inertia)


def attached_bodies(vehicle: Vehicle, ts: TimeSlice, layout: Layout) -> list[AttachedBody]:
    """The slosh masses and engines of ``vehicle`` at ``ts`` as attached bodies."""
    body = ts.modes.body
    if body != vehicle.fem_body:
        raise ModelError(
            f"{vehicle.source}: slice {ts.name!r} mode data declare {body} but the vehicle declares "
            f"fem_body {vehicle.fem_body}; which masses the FEM contains must be stated once"
        )
    out: list[AttachedBody] = []
    n = layout.n
    a_x = ts.axial_acceleration
    for state in ts.slosh:
        if state.mass <= 0:
            continue
        tank = vehicle.tank(state.tank)
        cols = layout.slosh_cols.get(tank.name, {})
        model = layout.slosh_models.get(tank.name, "spring")
        j_trans, j_rot = np.zeros((3, n)), np.zeros((3, n))
        position, length = np.asarray(state.position, dtype=float), 0.0
        if model == "pendulum" and cols:
            length = float(state.pendulum_length)
            if not (length > 0 and a_x > 0):
                raise ModelError(
                    f"slice {ts.name!r}: pendulum slosh in tank {tank.name!r} needs a positive "
                    f"length (got {length:g} m) and axial acceleration (got {a_x:g} m/s²)"
                )
            if abs(a_x / length - state.frequency**2) > _PENDULUM_RTOL * state.frequency**2:
                raise ModelError(
                    f"slice {ts.name!r}: tank {tank.name!r} pendulum length {length:g} m gives "
                    f"ω = √(a_x/L) = {np.sqrt(a_x / length):.6g} rad/s at a_x = {a_x:.6g} m/s², but "
                    f"the declared slosh frequency is {state.frequency:.6g} rad/s; expected "
                    f"L = a_x/ω² = {a_x / state.frequency**2:.6g} m"
                )
            position = np.asarray(state.hinge, dtype=float)
            for axis, col in cols.items():
                j_rot[:, col] = ROTATION_AXIS[axis]
        else:
            for axis, col in cols.items():
                j_trans[:, col] = LATERAL[axis]
        out.append(
            AttachedBody(
                f"slosh.{tank.name}",
                "slosh",
                float(state.mass),
                tank.station,
                position,
                length,
                np.zeros((3, 3)),
                j_trans,
                j_rot,
                body.includes_slosh,
            )
        )
    for k, eng in enumerate(steering_engines(vehicle, ts)):
        i_c = eng.inertia_gimbal - eng.mass * eng.cg_offset * eng.cg_offset
        if i_c < -1e-9 * max(eng.inertia_gimbal, 1e-30) or eng.mass < 0:
            raise ModelError(
                f"{vehicle.source}: engine {eng.name!r}: inertia about the gimbal {eng.inertia_gimbal:g} "
                f"kg·m² is less than m_e·l_e² = {eng.mass * eng.cg_offset**2:g} kg·m²"
            )
        j_rot = layout.engine_rotation(k)
        out.append(
            AttachedBody(
                f"engine.{eng.name}",
                "engine",
                float(eng.mass),
                eng.station,
                np.asarray(eng.position, dtype=float),
                float(eng.cg_offset),
                np.diag([0.0, max(i_c, 0.0), max(i_c, 0.0)]),
                np.zeros((3, n)),
                j_rot,
                body.includes_engines,
            )
        )
    return out


def body_part(ts: TimeSlice, bodies: list[AttachedBody]) -> RigidPart:
    """Rigid properties of the elastic body: the whole vehicle less the bodies not in the FEM."""
    whole = RigidPart(
        "vehicle",
        float(ts.mass.mass),
        np.asarray(ts.mass.cg, dtype=float),
        np.asarray(ts.mass.inertia, dtype=float),
    )
    parts = [b.part() for b in bodies if not b.in_fem]
    return remove_parts(whole, parts, where=f"slice {ts.name!r}")


def _body_jacobians(layout: Layout, b: AttachedBody, *, locked: bool):
    _, ju, jr, _, _ = layout.point(b.station, b.position, what=b.name)
    jw = jr if locked else jr + b.j_rot
    jv = ju + (0.0 if locked else b.j_trans) - cross_matrix(-b.length * X_HAT) @ jw
    return jv, jw


def inertia_matrix(layout: Layout, part: RigidPart, bodies: list[AttachedBody]) -> np.ndarray:
    """The generalised mass matrix (n, n) over all coordinates."""
    p_b = np.asarray(part.cg) - layout.cg
    jv = layout.j_t - cross_matrix(p_b) @ layout.j_th
    m = part.mass * jv.T @ jv + layout.j_th.T @ np.asarray(part.inertia) @ layout.j_th
    m[layout.mode_cols, layout.mode_cols] += 1.0
    for b in bodies:
        for locked, sign in ((False, 1.0), (True, -1.0)):
            if locked and not b.in_fem:
                continue
            jv, jw = _body_jacobians(layout, b, locked=locked)
            m += sign * (b.mass * jv.T @ jv + jw.T @ b.inertia @ jw)
    return 0.5 * (m + m.T)


def _h_true(layout: Layout, b: AttachedBody) -> np.ndarray:
    _, _, jr, phi, _ = layout.point(b.station, b.position, what=b.name)
    h = h_rigid_axial(layout.j_th, b.position - layout.cg)
    h += h_rotation_displacement(layout.j_th, layout.flex(phi))
    h += h_rotation_displacement(jr, b.j_trans)
    h += h_offset(jr + b.j_rot, b.length)
    return h


def _h_continuum(layout: Layout, b: AttachedBody) -> np.ndarray:
    _, _, _, phi, sigma = layout.point(b.station, b.position, what=b.name)
    u_cg = phi - cross_matrix(-b.length * X_HAT) @ sigma
    h = h_rigid_axial(layout.j_th, b.cg - layout.cg)
    return h + h_rotation_displacement(layout.j_th, layout.flex(u_cg))


def axial_stiffness(layout: Layout, a_x: float, part: RigidPart, bodies: list[AttachedBody]):
    """Stiffness (n, n) of the pseudo-gravity ``−m a_x X̂`` on every mass."""
    h = part.mass * h_rigid_axial(layout.j_th, np.asarray(part.cg) - layout.cg)
    for b in bodies:
        h = h + b.mass * _h_true(layout, b)
        if b.in_fem:
            h = h - b.mass * _h_continuum(layout, b)
    return 2.0 * a_x * h


def elastic_terms(layout: Layout, ts: TimeSlice) -> tuple[np.ndarray, np.ndarray]:
    """Damping and stiffness (n, n) of the modes and the slosh springs and dampers."""
    n = layout.n
    c, k = np.zeros((n, n)), np.zeros((n, n))
    w = np.asarray(ts.modes.frequencies, dtype=float)[layout.mode_indices]
    z = np.asarray(ts.modes.damping, dtype=float)[layout.mode_indices]
    c[layout.mode_cols, layout.mode_cols] += 2.0 * z * w
    k[layout.mode_cols, layout.mode_cols] += w**2
    for state in ts.slosh:
        cols = layout.slosh_cols.get(state.tank)
        if not cols:
            continue
        m, ws, zs = float(state.mass), float(state.frequency), float(state.damping)
        for col in cols.values():
            if layout.slosh_models[state.tank] == "spring":
                k[col, col] += m * ws**2
                c[col, col] += 2.0 * zs * m * ws
            else:
                c[col, col] += 2.0 * zs * ws * m * float(state.pendulum_length) ** 2
    return c, k
