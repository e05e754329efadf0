"""External forces: thrust (follower), axial drag, aerodynamic normal force and wind.

Generalised forces ``Q = Σ Jᵀ f`` by virtual work, linearised in q; position-dependent parts go
into the stiffness as ``K = −∂Q/∂q``, velocity-dependent parts into ``C = −∂Q/∂q̇``.

Thrust (per engine, magnitude ``T``, acting along the nozzle axis through the gimbal ``g``). The
nozzle axis is ``x̂`` turned by ``Ω = θ + Σ(g) q + β`` (rigid attitude, local structural slope —
the *follower* effect — and gimbal deflection), so its lateral part is ``Ω × x̂`` and the gimbal
point moves by ``J_u(g) q`` laterally and by ``X₂(g)`` (second order) axially:

    Q = T J_u(g)ᵀ (Ω × x̂) + T ∂X₂(g)/∂q

In the planar pitch form (gimbal at ``x_g = −l_c`` on the axis, one mode with ``φ_g``, ``σ_g``
there, ``β = −δ``) this is ``Q_z = T (θ + σ_g q − δ)``, ``Q_θ = T l_c δ − T (φ_g + l_c σ_g) q`` and
``Q_q = T φ_g (σ_g q − δ)``: the control force ``−T_c δ`` and moment ``+T_c l_c δ`` of docs/theory/conventions.md, the follower terms ``T σ_g`` and the moment ``−T φ_g q`` of the thrust acting at the
displaced gimbal. The thrust passes through the gimbal, so it does no work on the nozzle angle.
Fixed engines have ``β = 0``; engines not firing at the slice (absent from its thrust table)
exert nothing. With ``follower_thrust=False`` the local slope is left out of ``Ω``.

Axial force ``D`` (drag), along the body axis through the c.g.: ``Q = −D J_tᵀ (θ × x̂)``; with the
thrust this gives the ``(F − D) θ`` term of the translation equation. It has no flexible terms.

Aerodynamic normal force (docs/theory/plant.md), per lateral plane: ``N α`` along the plane's lateral
direction at the centre of pressure on the vehicle axis, with ``α = θ − ż/V + α_w`` (pitch; yaw:
``ψ − ẏ/V + β_w`` and ``N = N_β``). The wind angle is the input ``wind.{plane}.alpha``. With
``aero_on_modes`` the same lumped force also does work through the mode displacement at the
centre of pressure (shapes interpolated in x): a documented lumped approximation, not a strip
theory; the local angle of attack from the structural slope is not included.
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from ..vehicle.model import TimeSlice, Vehicle
from .kinematics import (
    LATERAL,
    ROTATION_AXIS,
    X_HAT,
    cross_matrix,
    h_rigid_axial,
    h_rotation_displacement,
)
from .layout import Layout
from .mixing import steering_engines

__all__ = ["thrust_stiffness", "drag_stiffness", "aero_terms"]

_XC = cross_matrix(X_HAT)


def thrust_stiffness(layout: Layout, vehicle: Vehicle, ts: TimeSlice) -> np.ndarray:
    """Stiffness (n, n) of the follower thrust of every engine."""
    names = {e.name for e in vehicle.engines}
    unknown = sorted(set(ts.thrust) - names)
    if unknown:
        raise ModelError(
            f"slice {ts.name!r}: thrust given for unknown engines {unknown}; engines are "
            f"{sorted(names)}"
        )
    k_mat = np.zeros((layout.n, layout.n))
    steering = [e.name for e in steering_engines(vehicle, ts)]
    for eng in vehicle.engines:
        if eng.name not in ts.thrust:
            continue  # not firing at this slice: structure only
        thrust = float(ts.thrust[eng.name])
        j_beta = np.zeros((3, layout.n))
        if eng.name in steering:
            j_beta = layout.engine_rotation(steering.index(eng.name))
        if thrust == 0.0:
            continue
        p, ju, jr, phi, _ = layout.point(eng.station, eng.position, what=f"engine {eng.name!r}")
        h = h_rigid_axial(layout.j_th, p) + h_rotation_displacement(layout.j_th, layout.flex(phi))
        k_mat -= 2.0 * thrust * h
        omega = (jr if layout.options.follower_thrust else layout.j_th) + j_beta
        k_mat += thrust * ju.T @ _XC @ omega
    return k_mat


def drag_stiffness(layout: Layout, ts: TimeSlice) -> np.ndarray:
    """Stiffness (n, n) of the axial force D along the turned body axis."""
    return -float(ts.drag) * layout.j_t.T @ _XC @ layout.j_th


def aero_terms(layout: Layout, ts: TimeSlice):
    """``(C, K, wind)``: aerodynamic damping and stiffness (n, n) and wind columns (n,)."""
    n = layout.n
    c_mat, k_mat, wind = np.zeros((n, n)), np.zeros((n, n)), {}
    speed = float(ts.velocity)
    point = np.array([float(ts.aero.x_cp), 0.0, 0.0])
    p = point - layout.cg
    j_cp = layout.j_t - cross_matrix(p) @ layout.j_th
    if layout.options.aero_on_modes:
        phi, _ = layout.shapes.along_axis(float(ts.aero.x_cp), point)
        j_cp = j_cp + layout.flex(phi)
    for axis in layout.options.lateral_axes:
        slope = float(ts.aero.n_alpha if axis == "pitch" else ts.aero.n_beta)
        e, r = LATERAL[axis], ROTATION_AXIS[axis]
        force = slope * j_cp.T @ e
        wind[f"wind.{axis}.alpha"] = force
        if slope == 0.0:
            continue
        if not speed > 0:
            raise ModelError(
                f"slice {ts.name!r}: aerodynamic slope {slope:g} N/rad in {axis} needs a positive "
                f"airspeed (got {speed:g} m/s)"
            )
        k_mat -= np.outer(force, r @ layout.j_th)
        c_mat += np.outer(force, e @ layout.j_t) / speed
    return c_mat, k_mat, wind
