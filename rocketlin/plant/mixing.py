"""Engine mixing: from axis commands (pitch, yaw, roll) to the deflections of gimballed engines.

Engine ``k`` at gimbal ``r_k`` (relative to the c.g.) with thrust ``T_k`` turns its thrust line by
``(δ_p, δ_y)``; its lateral force is ``T_k (0, −δ_y, δ_p)`` in the body frame (domain.md §2: a
positive pitch deflection gives the nose-up moment ``+T l δ`` and the planar lateral force
``−T δ``; yaw mirrors it), and its moment about the c.g. ``r_k × f``. Stacking the moments
(pitch, yaw, roll) per unit deflection gives the effectiveness ``E`` (3 × 2n). The mixing matrix
asks each axis command to produce the moment of a single equivalent engine:

    E · X = diag(Σ T_k l_k, Σ T_k l_k, Σ T_k ρ_k)

(``l_k`` the gimbal distance aft of the c.g., ``ρ_k`` its radial offset; a unit roll command turns
every engine tangentially by one radian), solved in the least-squares minimum-norm sense
``X = E⁺ D``. Axes no engine can serve (roll with all engines on the axis) get a zero column.
When any gimballed engine has no thrust at the slice unit thrust is used, so the matrix is
geometric. ``ControllerSpec.mixing`` overrides the derivation.

:func:`with_axis_inputs` turns a three-axis plant with per-engine inputs
``tvc.{engine}.{plane}.…`` into one with axis inputs ``tvc.{axis}.…`` through this matrix, so
planar and three-axis loops are assembled alike.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import ModelError
from ..vehicle.model import Engine, TimeSlice, Vehicle
from .model import PlantModel

__all__ = ["MIXING_AXES", "engine_mixing", "with_axis_inputs"]

MIXING_AXES = ("pitch", "yaw", "roll")
"""Column order of every mixing matrix."""

_X = np.array([1.0, 0.0, 0.0])
_Y = np.array([0.0, 1.0, 0.0])
_Z = np.array([0.0, 0.0, 1.0])


def _effectiveness(engines: list[Engine], thrusts: np.ndarray, cg: np.ndarray) -> np.ndarray:
    e = np.zeros((3, 2 * len(engines)))
    for k, (eng, thrust) in enumerate(zip(engines, thrusts, strict=True)):
        r = np.asarray(eng.position, dtype=float) - cg
        for j, force in enumerate((thrust * _Z, -thrust * _Y)):
            m = np.cross(r, force)
            e[:, 2 * k + j] = (m @ _Y, m @ _Z, m @ _X)
    return e


def engine_mixing(vehicle: Vehicle, time_slice: TimeSlice) -> np.ndarray:
    """Mixing matrix (2·n_gimballed, 3) of ``vehicle`` at ``time_slice``.

    Rows are (δ_p, δ_y) of each gimballed engine in vehicle order; columns (pitch, yaw, roll)
    axis commands, rad per rad. ``vehicle.controller.mixing`` is used when given: shape
    (2·n_gimballed or 2·n_engines, 2 or 3); rows of fixed engines and a missing roll column are
    dropped and zero-filled.
    """
    gimballed = [e for e in vehicle.engines if e.gimballed]
    n = len(gimballed)
    given = vehicle.controller.mixing
    if given is not None:
        mix = np.asarray(given, dtype=float)
        if mix.ndim != 2 or mix.shape[1] not in (2, 3):
            raise ModelError(
                f"{vehicle.source}: controller.mixing must have shape (2·n_engines, 2 or 3) with "
                f"columns (pitch, yaw[, roll]); got {mix.shape}"
            )
        if mix.shape[0] == 2 * len(vehicle.engines) and len(vehicle.engines) != n:
            keep = [r for k, e in enumerate(vehicle.engines) if e.gimballed for r in (2 * k, 2 * k + 1)]
            mix = mix[keep]
        if mix.shape[0] != 2 * n:
            raise ModelError(
                f"{vehicle.source}: controller.mixing has {mix.shape[0]} rows; expected 2 per "
                f"gimballed engine ({2 * n}: δ_p, δ_y of {[e.name for e in gimballed]})"
            )
        if mix.shape[1] == 2:
            mix = np.hstack([mix, np.zeros((2 * n, 1))])
        return mix
    if n == 0:
        return np.zeros((0, 3))
    thrusts = np.array([float(time_slice.thrust.get(e.name, 0.0)) for e in gimballed])
    if not np.all(thrusts > 0):
        thrusts = np.ones(n)
    cg = np.asarray(time_slice.mass.cg, dtype=float)
    e = _effectiveness(gimballed, thrusts, cg)
    arms = np.array([-(np.asarray(g.position) - cg)[0] for g in gimballed])
    radii = np.array([np.hypot(*(np.asarray(g.position) - cg)[1:]) for g in gimballed])
    target = np.diag([thrusts @ arms, thrusts @ arms, thrusts @ radii])
    mix = np.linalg.pinv(e, rcond=1e-10) @ target
    mix[np.abs(mix) < 1e-12 * max(1.0, np.max(np.abs(mix)))] = 0.0
    return mix


def with_axis_inputs(plant: PlantModel) -> PlantModel:
    """The plant with axis-level engine inputs ``tvc.{axis}.…`` through its mixing matrix.

    Per-engine inputs ``tvc.{engine}.{plane}.{kind}`` (kind ``delta``, ``delta_dot``,
    ``delta_ddot`` or ``torque``) are replaced by ``tvc.{axis}.{kind}`` for each axis the
    mixing serves, ``u_engine = X u_axis``. With torque-driven engines the axis outputs
    ``tvc.{axis}.delta`` and ``.delta_dot`` (``X⁺`` applied to the engine angles) are added; the
    engine outputs stay. A plant that already has axis inputs is returned unchanged.
    """
    if plant.axis_level:
        return plant
    mix = np.asarray(plant.mixing)
    axes = [a for j, a in enumerate(MIXING_AXES) if np.any(mix[:, j] != 0.0)]
    cols = [MIXING_AXES.index(a) for a in axes]
    kinds = ("torque",) if plant.formulation.get("engine") == "torque" else (
        "delta", "delta_dot", "delta_ddot")
    engine_inputs = {f"tvc.{row}.{kind}" for row in plant.mixing_rows for kind in kinds}
    keep = [i for i, name in enumerate(plant.inputs) if name not in engine_inputs]
    new_b, new_d, names = [], [], []
    for kind in kinds:
        idx = [plant.inputs.index(f"tvc.{row}.{kind}") for row in plant.mixing_rows]
        for a, j in zip(axes, cols, strict=True):
            new_b.append(plant.B[:, idx] @ mix[:, j])
            new_d.append(plant.D[:, idx] @ mix[:, j])
            names.append(f"tvc.{a}.{kind}")
    b = np.column_stack(new_b + [plant.B[:, i] for i in keep]) if names or keep else plant.B
    d = np.column_stack(new_d + [plant.D[:, i] for i in keep]) if names or keep else plant.D
    inputs = tuple(names) + tuple(plant.inputs[i] for i in keep)
    cq, cv, ca, outputs = plant.Cq, plant.Cv, plant.Ca, plant.outputs
    if kinds == ("torque",):
        pinv = np.linalg.pinv(mix[:, cols])
        rows_q, rows_v, extra = [], [], []
        for a, w in zip(axes, pinv, strict=True):
            for suffix, target in (("delta", rows_q), ("delta_dot", rows_v)):
                row = np.zeros(len(plant.coordinates))
                for r, wr in zip(plant.mixing_rows, w, strict=True):
                    row[plant.coordinate_index(f"tvc.{r}.delta")] += wr
                target.append((len(extra), row))
                extra.append(f"tvc.{a}.{suffix}")
        z = np.zeros((len(extra), len(plant.coordinates)))
        q_add, v_add = z.copy(), z.copy()
        for i, row in rows_q:
            q_add[i] = row
        for i, row in rows_v:
            v_add[i] = row
        cq, cv, ca = np.vstack([cq, q_add]), np.vstack([cv, v_add]), np.vstack([ca, z])
        d = np.vstack([d, np.zeros((len(extra), d.shape[1]))])
        outputs = outputs + tuple(extra)
    return replace(plant, B=b, D=d, inputs=inputs, Cq=cq, Cv=cv, Ca=ca, outputs=outputs,
                   axis_level=True)
