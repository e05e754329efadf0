"""Engine mixing: from axis commands (pitch, yaw, roll) to the deflections of gimballed engines.

Engine ``k`` at gimbal ``r_k`` (relative to the c.g.) with thrust ``T_k`` turns its thrust line by
``(δ_p, δ_y)``; its lateral force is ``T_k (0, −δ_y, δ_p)`` in the body frame (docs/theory/conventions.md: a
positive pitch deflection gives the nose-up moment ``+T l δ`` and the planar lateral force
``−T δ``; yaw mirrors it), and its moment about the c.g. ``r_k × f``. Stacking the moments
(pitch, yaw, roll) per unit deflection gives the effectiveness ``E`` (3 × 2n). The mixing matrix
asks each axis command to produce the moment of a single equivalent engine:

    E · X = diag(Σ T_k l_k, Σ T_k l_k, Σ T_k ρ_k)

(``l_k`` the gimbal distance aft of the c.g., ``ρ_k`` its radial offset; a unit roll command turns
every engine tangentially by one radian), solved in the least-squares minimum-norm sense
``X = E⁺ D``. Axes no engine can serve (roll with all engines on the axis) get a zero column.
When any steering engine has no thrust at the slice unit thrust is used, so the matrix is
geometric. ``ControllerSpec.mixing`` overrides the derivation. Only *steering* engines take
part: gimballed and listed in the slice's thrust table (vehicles/README.md).

:func:`with_axis_inputs` turns a three-axis plant with per-engine inputs
``tvc.{engine}.{plane}.…`` into one with axis inputs ``tvc.{axis}.…`` through this matrix, so
planar and three-axis loops are assembled alike.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..axes import AXES
from ..errors import ModelError
from ..vehicle.model import Engine, TimeSlice, Vehicle
from .model import PlantModel

__all__ = ["MIXING_AXES", "steering_engines", "engine_mixing", "with_axis_inputs"]

MIXING_AXES = AXES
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


def steering_engines(vehicle: Vehicle, time_slice: TimeSlice) -> list[Engine]:
    """The engines that steer at ``time_slice``: gimballed and listed in its thrust table.

    Fixed engines and engines that do not fire at the slice (an upper-stage engine before
    ignition) are structure: they neither deflect nor move relative to the body.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    time_slice : TimeSlice
        The slice (its thrust table names the firing engines).

    Returns
    -------
    list of Engine
        In vehicle order.
    """
    return [e for e in vehicle.engines if e.gimballed and e.name in time_slice.thrust]


def engine_mixing(vehicle: Vehicle, time_slice: TimeSlice) -> np.ndarray:
    """Mixing matrix (2·n_steering, 3) of ``vehicle`` at ``time_slice``.

    Rows are (δ_p, δ_y) of each steering engine (:func:`steering_engines`) in vehicle order;
    columns (pitch, yaw, roll) axis commands, rad per rad. ``vehicle.controller.mixing`` is used
    when given, with 2 rows per engine of the vehicle, per gimballed engine or per steering
    engine, and 2 or 3 columns; the rows of the steering engines are taken and a missing roll
    column is zero.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle: its engines (positions in m, body frame) and ``controller.mixing`` when
        given.
    time_slice : TimeSlice
        The slice: which engines thrust, their thrust in N and the c.g. in m.

    Returns
    -------
    ndarray, shape (2·n_steering, 3)
        The mixing matrix, rad per rad.
    """
    steering = steering_engines(vehicle, time_slice)
    n = len(steering)
    given = vehicle.controller.mixing
    if given is not None:
        mix = np.asarray(given, dtype=float)
        if mix.ndim != 2 or mix.shape[1] not in (2, 3):
            raise ModelError(
                f"{vehicle.source}: controller.mixing must have shape (2·n_engines, 2 or 3) with "
                f"columns (pitch, yaw[, roll]); got {mix.shape}"
            )
        for group in (list(vehicle.engines), [e for e in vehicle.engines if e.gimballed], steering):
            if mix.shape[0] == 2 * len(group):
                rows = [r for k, e in enumerate(group) if e in steering for r in (2 * k, 2 * k + 1)]
                mix = mix[rows]
                break
        else:
            raise ModelError(
                f"{vehicle.source}: controller.mixing has {mix.shape[0]} rows; expected 2 per "
                f"engine ({2 * len(vehicle.engines)}), per gimballed engine or per steering "
                f"engine at slice {time_slice.name!r} ({2 * n}: {[e.name for e in steering]})"
            )
        if mix.shape[1] == 2:
            mix = np.hstack([mix, np.zeros((2 * n, 1))])
        return mix
    if n == 0:
        return np.zeros((0, 3))
    thrusts = np.array([float(time_slice.thrust[e.name]) for e in steering])
    if not np.all(thrusts > 0):
        thrusts = np.ones(n)
    cg = np.asarray(time_slice.mass.cg, dtype=float)
    e = _effectiveness(steering, thrusts, cg)
    arms = np.array([-(np.asarray(g.position) - cg)[0] for g in steering])
    radii = np.array([np.hypot(*(np.asarray(g.position) - cg)[1:]) for g in steering])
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

    Parameters
    ----------
    plant : PlantModel
        A plant with per-engine inputs and its mixing matrix.

    Returns
    -------
    PlantModel
        The plant with axis-level inputs.
    """
    if plant.axis_level:
        return plant
    mix = np.asarray(plant.mixing)
    cols = [j for j in range(len(MIXING_AXES)) if np.any(mix[:, j] != 0.0)]
    torque = plant.formulation.get("engine") == "torque"
    kinds = ("torque",) if torque else ("delta", "delta_dot", "delta_ddot")
    engine_inputs = {f"tvc.{row}.{kind}" for row in plant.mixing_rows for kind in kinds}
    keep = [i for i, name in enumerate(plant.inputs) if name not in engine_inputs]
    b_cols, d_cols, names = [], [], []
    for kind in kinds:
        idx = [plant.inputs.index(f"tvc.{row}.{kind}") for row in plant.mixing_rows]
        for j in cols:
            b_cols.append(plant.B[:, idx] @ mix[:, j])
            d_cols.append(plant.D[:, idx] @ mix[:, j])
            names.append(f"tvc.{MIXING_AXES[j]}.{kind}")
    b = np.column_stack(b_cols + [plant.B[:, i] for i in keep]).reshape(plant.B.shape[0], -1)
    d = np.column_stack(d_cols + [plant.D[:, i] for i in keep]).reshape(plant.D.shape[0], -1)
    changes = dict(B=b, D=d, inputs=tuple(names) + tuple(plant.inputs[i] for i in keep))
    if torque:
        # axis angles δ_axis = X⁺ δ_engine (and rates), appended to the outputs
        n = len(plant.coordinates)
        engine_cols = [plant.coordinate_index(f"tvc.{row}.delta") for row in plant.mixing_rows]
        to_axis = np.zeros((len(cols), n))
        to_axis[:, engine_cols] = np.linalg.pinv(mix[:, cols])
        zero = np.zeros_like(to_axis)
        extra = [
            f"tvc.{MIXING_AXES[j]}.{suffix}" for suffix in ("delta", "delta_dot") for j in cols
        ]
        changes.update(
            Cq=np.vstack([plant.Cq, to_axis, zero]),
            Cv=np.vstack([plant.Cv, zero, to_axis]),
            Ca=np.vstack([plant.Ca, zero, zero]),
            D=np.vstack([d, np.zeros((2 * len(cols), d.shape[1]))]),
            outputs=plant.outputs + tuple(extra),
        )
    return replace(plant, axis_level=True, **changes)
