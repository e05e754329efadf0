"""The generalised coordinates of a plant model and their rigid and relative Jacobians.

Coordinates, in this order (planar models keep those of their plane only):

- rigid body, about the whole-vehicle c.g. of the slice: ``pitch.z`` (lateral translation along
  the planar "up" direction −z of the body frame, m), ``pitch.theta`` (rotation about body y,
  rad), ``yaw.y`` (translation along body y, m), ``yaw.psi`` (rotation about body z, rad),
  ``roll.phi`` (rotation about body x, rad). A point at station x then moves by ``z + x·θ`` in
  the pitch plane and ``y + x·ψ`` in the yaw plane;
- bending modes ``{label}.{plane}.q`` (planar) or ``{label}.q`` (three-axis), lowest frequency
  first; a mode takes part in a plane when its shapes there (pitch: tz, ry; yaw: ty, rz;
  three-axis: any of ty, tz, rx, ry, rz) are not all zero;
- slosh, per tank and lateral plane: ``slosh.{tank}.{plane}.x`` (spring-mass: displacement of the
  slosh mass relative to the tank along the plane's lateral direction, m) or
  ``slosh.{tank}.{plane}.angle`` (pendulum angle relative to the tank, about the plane's rotation
  axis, rad);
- engines: ``tvc.{plane}.delta`` (planar: the steering engines — gimballed and firing at the
  slice — deflect by the mixing column of the axis) or ``tvc.{engine}.{plane}.delta``
  (three-axis), rad. The nozzle rotation vector is
  ``β = −(0, δ_p, δ_y)`` so that ``δ_p > 0`` gives the nose-up moment ``+T l δ_p`` (docs/theory/conventions.md).
  With prescribed engine motion these coordinates are not states: they are moved to the inputs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..axes import PLANAR_AXES
from ..errors import ModelError
from ..vehicle.model import TimeSlice, Vehicle
from .kinematics import LATERAL, ROTATION_AXIS, ShapeSampler, plane_mask, point_jacobians
from .mixing import MIXING_AXES, engine_mixing, steering_engines
from .options import PlantOptions

__all__ = ["Layout", "make_layout"]

_RIGID = {
    "pitch": (("pitch.z", "t", LATERAL["pitch"]), ("pitch.theta", "r", ROTATION_AXIS["pitch"])),
    "yaw": (("yaw.y", "t", LATERAL["yaw"]), ("yaw.psi", "r", ROTATION_AXIS["yaw"])),
    "roll": (("roll.phi", "r", ROTATION_AXIS["roll"]),),
}
_PARTICIPATION = {"pitch": [2, 4], "yaw": [1, 5], "three_axis": [1, 2, 3, 4, 5]}


@dataclass(frozen=True)
class Layout:
    """Coordinates of one plant build (internal to the builder; arrays are plain numpy)."""

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    prescribed: np.ndarray
    j_t: np.ndarray
    j_th: np.ndarray
    mode_cols: np.ndarray
    mode_indices: np.ndarray
    shapes: ShapeSampler
    cg: np.ndarray
    options: PlantOptions
    slosh_cols: Mapping[str, Mapping[str, int]] = field(default_factory=dict)
    slosh_models: Mapping[str, str] = field(default_factory=dict)
    engine_cols: tuple[int, ...] = ()
    engine_dirs: np.ndarray | None = None
    mixing: np.ndarray | None = None
    mixing_rows: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        """Number of coordinates (free and prescribed)."""
        return len(self.names)

    def flex(self, shape: np.ndarray) -> np.ndarray:
        """A (3, k) mode-shape block placed in the mode columns of a (3, n) matrix."""
        out = np.zeros((3, self.n))
        if len(self.mode_cols):
            out[:, self.mode_cols] = shape
        return out

    def point(self, station: str, position, *, what: str):
        """``(p, J_u, J_r, Φ, Σ)`` of a body point: relative position (3,), Jacobians (3, n),
        shapes (3, k) at the point."""
        position = np.asarray(position, dtype=float)
        phi, sigma = self.shapes.at(station, position, what=what)
        p = position - self.cg
        ju, jr = point_jacobians(self.j_t, self.j_th, self.mode_cols, phi, sigma, p)
        return p, ju, jr, phi, sigma

    def engine_rotation(self, k: int) -> np.ndarray:
        """Nozzle rotation Jacobian (3, n) of steering engine ``k`` relative to the body."""
        out = np.zeros((3, self.n))
        for col, g in zip(self.engine_cols, self.engine_dirs, strict=True):
            out[1, col] = -g[2 * k]
            out[2, col] = -g[2 * k + 1]
        return out


def _select_modes(ts: TimeSlice, options: PlantOptions) -> list[int]:
    modes = ts.modes
    comps = _PARTICIPATION[options.plane]
    keep = []
    for i in range(modes.count):
        shape = np.abs(np.asarray(modes.shapes[:, :, i]))
        scale = float(np.max(shape)) if shape.size else 0.0
        if scale > 0 and float(np.max(shape[:, comps])) > 1e-9 * scale:
            keep.append(i)
    keep.sort(key=lambda i: float(modes.frequencies[i]))
    if options.max_mode_frequency is not None:
        keep = [i for i in keep if modes.frequencies[i] <= options.max_mode_frequency]
    if options.n_modes is not None:
        keep = keep[: int(options.n_modes)]
    return keep


def make_layout(vehicle: Vehicle, ts: TimeSlice, options: PlantOptions) -> Layout:
    """Coordinates of ``vehicle`` at ``ts`` for ``options`` (see the module docstring)."""
    names: list[str] = []
    kinds: list[str] = []
    t_cols: list[np.ndarray] = []
    r_cols: list[np.ndarray] = []

    def add(name, kind, t=None, r=None):
        names.append(name)
        kinds.append(kind)
        t_cols.append(np.zeros(3) if t is None else t)
        r_cols.append(np.zeros(3) if r is None else r)
        return len(names) - 1

    for axis in options.axes:
        for name, which, vec in _RIGID[axis]:
            add(name, "rigid", t=vec if which == "t" else None, r=vec if which == "r" else None)

    indices = _select_modes(ts, options)
    mode_cols = []
    for i in indices:
        label = ts.modes.labels[i]
        name = f"{label}.q" if options.plane == "three_axis" else f"{label}.{options.plane}.q"
        mode_cols.append(add(name, "mode"))

    slosh_cols: dict[str, dict[str, int]] = {}
    slosh_models: dict[str, str] = {}
    if options.include_slosh:
        for state in ts.slosh:
            if state.mass <= 0:
                continue
            tank = vehicle.tank(state.tank)
            model = tank.model if options.slosh == "declared" else options.slosh
            if model not in ("spring", "pendulum"):
                raise ModelError(
                    f"{vehicle.source}: tank {tank.name!r} declares slosh model {model!r}; "
                    "expected 'spring' or 'pendulum'"
                )
            slosh_models[tank.name] = model
            suffix = "x" if model == "spring" else "angle"
            slosh_cols[tank.name] = {
                axis: add(f"slosh.{tank.name}.{axis}.{suffix}", "slosh")
                for axis in options.lateral_axes
            }

    gimballed = steering_engines(vehicle, ts)
    mixing = engine_mixing(vehicle, ts)
    rows = tuple(f"{e.name}.{p}" for e in gimballed for p in PLANAR_AXES)
    engine_cols, engine_dirs = [], []
    if gimballed:
        if options.plane == "three_axis":
            for r, row in enumerate(rows):
                engine_cols.append(add(f"tvc.{row}.delta", "engine"))
                engine_dirs.append(np.eye(2 * len(gimballed))[r])
        else:
            col = mixing[:, MIXING_AXES.index(options.plane)]
            if np.any(col != 0):
                engine_cols.append(add(f"tvc.{options.plane}.delta", "engine"))
                engine_dirs.append(col)

    prescribed = np.array([k == "engine" and options.engine == "prescribed" for k in kinds])
    positions = {
        name: np.asarray(st.position, dtype=float) for name, st in vehicle.stations.items()
    }
    shapes = ShapeSampler(ts.modes, indices, positions, plane_mask(options.plane))
    n = len(names)
    return Layout(
        names=tuple(names),
        kinds=tuple(kinds),
        prescribed=prescribed,
        j_t=np.array(t_cols).T.reshape(3, n),
        j_th=np.array(r_cols).T.reshape(3, n),
        mode_cols=np.array(mode_cols, dtype=int),
        mode_indices=np.array(indices, dtype=int),
        shapes=shapes,
        cg=np.asarray(ts.mass.cg, dtype=float),
        options=options,
        slosh_cols=slosh_cols,
        slosh_models=slosh_models,
        engine_cols=tuple(engine_cols),
        engine_dirs=np.array(engine_dirs).reshape(len(engine_cols), 2 * len(gimballed)),
        mixing=mixing,
        mixing_rows=rows,
    )
