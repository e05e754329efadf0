"""Plant outputs: rate gyros, IMU attitude, accelerometers, blended rate, attitude, α, deflections.

Each output is ``y = c_q·q + c_v·q̇ + c_a·q̈ + d·u`` (docs/theory/plant.md), for the axes of the model
(``a`` = pitch, yaw, roll; accelerometers in the lateral planes only). At a sensor point ``p`` with
Jacobians ``J_u(p)``, ``J_r(p)`` (rigid plus mode shapes there):

- rate gyro ``{sensor}.{a}.rate`` = ``r_a · J_r q̇`` = θ̇ + Σ σ_i(x_r) q̇_i (rad/s);
- IMU attitude ``{sensor}.{a}.attitude`` = ``r_a · J_r q`` = θ + Σ σ_i(x_n) q_i (rad);
- accelerometer ``{sensor}.{a}.accel`` (m/s²): the specific force along the sensitive lateral
  axis ``e_a`` (pitch: −z, yaw: +y), which turns with the local rotation ``Ω = J_r q``. The
  nominal acceleration ``a_x X̂`` has the component ``a_x Ω·(e_a × x̂)`` on the turned axis, so
  ``f = e_a · J_u q̈ + a_x (e_a × x̂) · J_r q`` — in the pitch plane
  ``z̈ + x_a θ̈ + Σ φ_i q̈_i − a_x (θ + Σ σ_i q_i)``. Gravity is not included;
- navigation ``{sensor}.{a}.position`` = ``e_a · J_u q`` = z + x_n θ + Σ φ_i(x_n) q_i (m) and
  ``{sensor}.{a}.velocity`` = ``e_a · J_u q̇`` (m/s): the lateral position and velocity of the
  navigation point relative to the reference path (lateral planes only; drift feedback);
- blended rate ``rate.{a}`` = Σ w_k ``{gyro_k}.{a}.rate`` with ``ControllerSpec.rate_blend``
  weights, which must sum to 1;
- rigid attitude ``{a}.theta`` (θ, ψ or φ) and angle of attack ``{a}.alpha`` = θ − ż/V + α_w;
- with torque-driven engines the nozzle angles ``tvc.{…}.delta`` and rates ``tvc.{…}.delta_dot``;
- optional bending deflections ``{station}.{a}.deflection`` = Σ φ_i q_i along ``e_a`` (m).

``r_a`` is the rotation axis of ``a`` (y, z, x) and ``e_a`` its lateral direction.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ModelError
from ..vehicle.model import TimeSlice, Vehicle
from .kinematics import LATERAL, ROTATION_AXIS, X_HAT
from .layout import Layout

__all__ = ["OutputRow", "plant_outputs"]

_BLEND_ATOL = 1e-9


@dataclass
class OutputRow:
    """One output (internal to the builder): rows (n,) and direct terms by input name."""

    name: str
    cq: np.ndarray
    cv: np.ndarray
    ca: np.ndarray
    du: dict[str, float] = field(default_factory=dict)


def _row(layout: Layout, name, cq=None, cv=None, ca=None, du=None) -> OutputRow:
    z = np.zeros(layout.n)
    return OutputRow(
        name, z if cq is None else cq, z if cv is None else cv, z if ca is None else ca, du or {}
    )


def plant_outputs(layout: Layout, vehicle: Vehicle, ts: TimeSlice) -> list[OutputRow]:
    """All outputs of the plant, in a fixed order (sensors in vehicle order first)."""
    axes, lateral = layout.options.axes, layout.options.lateral_axes
    a_x = ts.axial_acceleration
    rows: list[OutputRow] = []
    gyro_rates: dict[tuple[str, str], np.ndarray] = {}
    for s in vehicle.sensors:
        _, ju, jr, _, _ = layout.point(s.station, s.position, what=f"sensor {s.name!r}")
        if s.kind == "rate_gyro":
            for a in axes:
                cv = ROTATION_AXIS[a] @ jr
                gyro_rates[(s.name, a)] = cv
                rows.append(_row(layout, f"{s.name}.{a}.rate", cv=cv))
        elif s.kind == "attitude":
            for a in axes:
                rows.append(_row(layout, f"{s.name}.{a}.attitude", cq=ROTATION_AXIS[a] @ jr))
        elif s.kind == "accelerometer":
            for a in lateral:
                e = LATERAL[a]
                rows.append(
                    _row(layout, f"{s.name}.{a}.accel", ca=e @ ju, cq=a_x * np.cross(e, X_HAT) @ jr)
                )
        elif s.kind == "navigation":
            for a in lateral:
                e = LATERAL[a]
                rows.append(_row(layout, f"{s.name}.{a}.position", cq=e @ ju))
                rows.append(_row(layout, f"{s.name}.{a}.velocity", cv=e @ ju))
        else:
            raise ModelError(
                f"{vehicle.source}: sensor {s.name!r} has kind {s.kind!r}; expected "
                "'rate_gyro', 'attitude', 'accelerometer' or 'navigation'"
            )
    blend = dict(vehicle.controller.rate_blend)
    if blend:
        gyros = {s.name for s in vehicle.sensors if s.kind == "rate_gyro"}
        bad = sorted(set(blend) - gyros)
        if bad:
            raise ModelError(
                f"{vehicle.source}: controller.rate_blend names {bad}, which are not rate gyros "
                f"(rate gyros: {sorted(gyros)})"
            )
        total = float(sum(blend.values()))
        if abs(total - 1.0) > _BLEND_ATOL:
            raise ModelError(
                f"{vehicle.source}: controller.rate_blend weights {blend} sum to {total:.12g}; "
                "they must sum to 1"
            )
        for a in axes:
            cv = sum(w * gyro_rates[(g, a)] for g, w in blend.items())
            rows.append(_row(layout, f"rate.{a}", cv=np.asarray(cv, dtype=float)))
    for a in axes:
        rows.append(_row(layout, f"{a}.theta", cq=ROTATION_AXIS[a] @ layout.j_th))
    for a in lateral:  # drift: lateral velocity of the reference point, m/s
        rows.append(_row(layout, f"{a}.drift_rate", cv=np.asarray(LATERAL[a] @ layout.j_t)))
    speed = float(ts.velocity)
    for a in lateral:
        cv = -(LATERAL[a] @ layout.j_t) / speed if speed > 0 else None
        rows.append(
            _row(
                layout,
                f"{a}.alpha",
                cq=ROTATION_AXIS[a] @ layout.j_th,
                cv=cv,
                du={f"wind.{a}.alpha": 1.0},
            )
        )
    if layout.options.engine == "torque":
        for col in layout.engine_cols:
            unit = np.zeros(layout.n)
            unit[col] = 1.0
            rows.append(_row(layout, layout.names[col], cq=unit))
            rows.append(_row(layout, f"{layout.names[col]}_dot", cv=unit))
    for st in layout.options.deflection_stations:
        if st not in vehicle.stations:
            raise ModelError(
                f"PlantOptions.deflection_stations: no station {st!r}; have {sorted(vehicle.stations)}"
            )
        phi, _ = layout.shapes.at(st, vehicle.stations[st].position, what=f"deflection at {st!r}")
        for a in lateral:
            rows.append(_row(layout, f"{st}.{a}.deflection", cq=LATERAL[a] @ layout.flex(phi)))
    return rows
