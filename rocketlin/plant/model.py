"""The linear plant: generalised-coordinate matrices and their first-order state space.

A :class:`PlantModel` holds the second-order model built by :func:`rocketlin.plant.build_plant`

    M q̈ + C q̇ + K q = B u                       (n free coordinates, m inputs)
    y = C_q q + C_v q̇ + C_a q̈ + D u             (p outputs)

and its first-order form with states ``x = [q, q̇]`` (rates named ``{coordinate}.dot``):

    ẋ = [[0, I], [−M⁻¹K, −M⁻¹C]] x + [[0], [M⁻¹B]] u
    y = [C_q − C_a M⁻¹K, C_v − C_a M⁻¹C] x + (D + C_a M⁻¹B) u

``M`` is factorised by Cholesky (it must be symmetric positive definite: a kinetic energy). When
it is not — the integrated-body formulation with many modes retained can lose definiteness
(Barrows & Orr 2021, sec. 2.6) — a :class:`~rocketlin.errors.MassMatrixError` names the slice,
its time and the number of bending modes, or, when the caller asked for warnings, a
:class:`MassMatrixWarning` is issued and an LU factorisation is used instead.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from .._frozen import frozen_array, frozen_mapping, value_object
from ..errors import MassMatrixError, ModelError
from ..linsys import LinearSystem

__all__ = ["PlantModel", "MassMatrixWarning"]


class MassMatrixWarning(UserWarning):
    """The generalised mass matrix is not positive definite (issued instead of the error)."""


@value_object
@dataclass(frozen=True, kw_only=True)
class PlantModel:
    """A linear launch-vehicle plant at one time slice.

    Parameters
    ----------
    coordinates : tuple of str, length n
        Free generalised coordinates (``pitch.z``, ``pitch.theta``, ``bend1.pitch.q``,
        ``slosh.lox.pitch.x``, ``tvc.pitch.delta`` …). Units: m for translations and slosh
        displacements, rad for angles, √kg·m for modal coordinates.
    kinds : tuple of str, length n
        ``'rigid'``, ``'mode'``, ``'slosh'`` or ``'engine'`` per coordinate.
    M, C, K : ndarray, shape (n, n)
        Generalised mass, damping and stiffness (SI).
    B : ndarray, shape (n, m)
        Generalised forces per unit input.
    inputs, outputs : tuple of str
        Input names (``tvc.pitch.delta`` rad, ``tvc.pitch.delta_dot`` rad/s, ``tvc.pitch.delta_ddot``
        rad/s², ``tvc.pitch.torque`` N·m, ``wind.pitch.alpha`` rad) and output names
        (``gyro.pitch.rate`` rad/s, ``imu.pitch.attitude`` rad, ``acc.pitch.accel`` m/s², …).
    Cq, Cv, Ca : ndarray, shape (p, n)
        Output maps from q, q̇ and q̈.
    D : ndarray, shape (p, m)
        Direct map from u.
    mode_frequencies : Mapping[str, float]
        Mode coordinate → its declared ω_i, rad/s.
    slice_name : str
        Label of the time slice (for messages).
    t : float
        Flight time of the slice, s.
    plane : str
        ``'pitch'``, ``'yaw'`` or ``'three_axis'``.
    formulation : Mapping[str, str]
        ``body`` (integrated / reduced / mixed), ``engine`` (prescribed / torque), ``slosh``.
    mixing : ndarray or None
        Engine mixing matrix (2·n_gimballed, 3): axis commands (pitch, yaw, roll) → engine
        deflections (δ_p, δ_y per gimballed engine).
    mixing_rows : tuple of str
        ``'{engine}.pitch'``, ``'{engine}.yaw'`` per row of ``mixing``.
    axis_level : bool
        True when the engine inputs are axis commands (planar models, or after
        :func:`rocketlin.plant.with_axis_inputs`).
    mass_matrix_check : {"error", "warn"}
    name : str
    """

    coordinates: tuple[str, ...]
    kinds: tuple[str, ...]
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    B: np.ndarray
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    Cq: np.ndarray
    Cv: np.ndarray
    Ca: np.ndarray
    D: np.ndarray
    mode_frequencies: Mapping[str, float] = field(default_factory=dict)
    slice_name: str = ""
    t: float = 0.0
    plane: str = "pitch"
    formulation: Mapping[str, str] = field(default_factory=dict)
    mixing: np.ndarray | None = None
    mixing_rows: tuple[str, ...] = ()
    axis_level: bool = True
    mass_matrix_check: str = "error"
    name: str = ""
    system: LinearSystem = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n, m, p = len(self.coordinates), len(self.inputs), len(self.outputs)
        for attr in ("coordinates", "kinds", "inputs", "outputs", "mixing_rows"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        if len(self.kinds) != n:
            raise ModelError(f"plant {self.name!r}: {len(self.kinds)} kinds for {n} coordinates")
        shapes = {
            "M": (n, n),
            "C": (n, n),
            "K": (n, n),
            "B": (n, m),
            "Cq": (p, n),
            "Cv": (p, n),
            "Ca": (p, n),
            "D": (p, m),
        }
        for attr, shape in shapes.items():
            arr = np.asarray(getattr(self, attr), dtype=float).reshape(shape)
            object.__setattr__(self, attr, frozen_array(arr))
        if self.mixing is not None:
            object.__setattr__(self, "mixing", frozen_array(self.mixing))
        object.__setattr__(self, "mode_frequencies", frozen_mapping(self.mode_frequencies))
        object.__setattr__(self, "formulation", frozen_mapping(self.formulation))
        object.__setattr__(self, "system", self._first_order())

    # ------------------------------------------------------------------ first-order form
    @property
    def n_modes(self) -> int:
        """Number of bending-mode coordinates retained."""
        return sum(1 for k in self.kinds if k == "mode")

    @property
    def states(self) -> tuple[str, ...]:
        """State names: the coordinates, then their rates ``{coordinate}.dot``."""
        return self.coordinates + tuple(f"{c}.dot" for c in self.coordinates)

    def _solver(self):
        n = len(self.coordinates)
        if n == 0:
            return lambda rhs: rhs
        where = (
            f"slice {self.slice_name!r} (t = {self.t:g} s), {self.formulation.get('body', '?')}-body "
            f"formulation with {self.n_modes} bending modes retained"
        )
        sym = 0.5 * (self.M + self.M.T)
        try:
            factor = sla.cho_factor(sym, lower=True, check_finite=True)
            return lambda rhs: sla.cho_solve(factor, rhs)
        except np.linalg.LinAlgError:
            eig = np.linalg.eigvalsh(sym)
            msg = (
                f"generalised mass matrix is not positive definite at {where}: smallest "
                f"eigenvalue {eig[0]:.3g} (largest {eig[-1]:.3g}); with integrated-body mode data "
                "retain fewer modes, or use reduced-body data (Barrows & Orr 2021, sec. 2.6)"
            )
            if self.mass_matrix_check != "warn":
                raise MassMatrixError(msg) from None
            warnings.warn(msg, MassMatrixWarning, stacklevel=4)
        lu = sla.lu_factor(sym)
        if not np.all(np.isfinite(lu[0])) or np.min(np.abs(np.diag(lu[0]))) <= 1e-14 * np.max(
            np.abs(sym)
        ):
            raise MassMatrixError(f"generalised mass matrix is singular at {where}")
        return lambda rhs: sla.lu_solve(lu, rhs)

    def _first_order(self) -> LinearSystem:
        n = len(self.coordinates)
        solve = self._solver()
        minv_k = solve(self.K) if n else self.K
        minv_c = solve(self.C) if n else self.C
        minv_b = solve(self.B) if n else self.B
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv_k, -minv_c]])
        b = np.vstack([np.zeros_like(self.B), minv_b])
        c = np.hstack([self.Cq - self.Ca @ minv_k, self.Cv - self.Ca @ minv_c])
        d = self.D + self.Ca @ minv_b
        return LinearSystem(a, b, c, d, self.states, self.inputs, self.outputs, name=self.name)

    # ------------------------------------------------------------------ conveniences
    def poles(self) -> np.ndarray:
        """Eigenvalues of the state matrix, rad/s, shape (2n,)."""
        return self.system.poles()

    def to_control(self):
        """A ``control.StateSpace`` with the same matrices and state, input and output names."""
        return self.system.to_control()

    def coordinate_index(self, name: str) -> int:
        """Index of coordinate ``name``."""
        try:
            return self.coordinates.index(name)
        except ValueError:
            raise ModelError(
                f"plant {self.name!r} has no coordinate {name!r}; have {list(self.coordinates)}"
            ) from None
