"""Free-free beam model of a launch vehicle: station-wise stiffness and mass; mass properties.

The vehicle is idealised as an Euler–Bernoulli beam along the body x axis (x forward, the beam axis
at y = z = 0), cut into elements between nodes at axial stations x_0 < x_1 < … < x_{n−1}. Each
element carries a constant mass per length and a constant bending stiffness in each lateral plane;
point masses (engines, payload, propellant lumps) sit at nodes. The finite element modes are in
:mod:`rocketlin.structures.beam_modes`.

Bending planes and stiffnesses (body frame, right-handed, see :mod:`rocketlin.frames`):

- ``ei_y`` = E·I_yy with I_yy = ∫ z² dA, the second moment of area about the y axis. It resists
  bending **in the x–z plane** (deflection t_z, rotation r_y = −dt_z/dx): the **pitch** plane.
- ``ei_z`` = E·I_zz with I_zz = ∫ y² dA, about the z axis. It resists bending **in the x–y plane**
  (deflection t_y, rotation r_z = +dt_y/dx): the **yaw** plane.

The section principal axes are taken along y and z, so the two planes decouple even when
``ei_y ≠ ei_z``.

Mass properties (:func:`mass_properties`) come from the same distribution the FEM uses:

    m    = Σ_e m_e h_e + Σ_k m_k
    x_cg = (Σ_e m_e (x_b² − x_a²)/2 + Σ_k m_k x_k) / m
    I_yy = Σ_e m_e [(x_b − x_cg)³ − (x_a − x_cg)³]/3 + Σ_k [m_k (x_k − x_cg)² + J_yy,k]
    I_zz = same translational sum + Σ_k J_zz,k
    I_xx = Σ_e j_e h_e + Σ_k J_xx,k

(slender beam: the lateral inertia of the distributed mass is ∫ m(x)(x − x_cg)² dx, section
rotary inertia neglected exactly as in the Euler–Bernoulli element; the roll inertia per length
j_e is an optional input, zero when omitted). These equal the rigid-body generalised masses of the
assembled FEM mass matrix (translation and rotation about the c.g.), which the tests check.
Products of inertia vanish because every mass lies on the beam axis.
"""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass, field

import numpy as np

from .._frozen import frozen_array, value_object
from ..errors import ModelError
from ..vehicle.model import MassProperties

__all__ = ["PointMass", "BeamModel", "mass_properties"]

_NODE_RTOL = 1e-9
"""Point-mass stations must match a node to within this fraction of the beam length."""


@value_object
@dataclass(frozen=True)
class PointMass:
    """A lumped mass on the beam axis at a node.

    Parameters
    ----------
    x : float
        Axial station, m, body frame; must coincide with a node of the beam.
    mass : float
        Mass, kg (> 0).
    inertia : array_like, shape (3,)
        Principal moments of inertia about the mass's own c.g., ``(J_xx, J_yy, J_zz)`` in
        kg·m² (≥ 0). J_yy adds rotary inertia to the pitch (x–z) plane, J_zz to the yaw (x–y)
        plane, J_xx only to the roll inertia of :func:`mass_properties`. Default zeros.
    name : str
        Label for messages (e.g. ``'engine'``).
    """

    x: float
    mass: float
    inertia: np.ndarray = field(default_factory=lambda: np.zeros(3))
    name: str = ""

    def __post_init__(self) -> None:
        label = f"point mass {self.name!r}" if self.name else "point mass"
        object.__setattr__(self, "x", _finite_scalar(self.x, f"{label}: x", "m"))
        mass = _finite_scalar(self.mass, f"{label}: mass", "kg")
        if mass <= 0.0:
            raise ModelError(f"{label}: mass must be > 0 kg; got {mass!r}")
        object.__setattr__(self, "mass", mass)
        inertia = np.asarray(self.inertia, dtype=float)
        if inertia.shape != (3,) or not np.all(np.isfinite(inertia)) or np.any(inertia < 0.0):
            raise ModelError(
                f"{label}: inertia must be 3 finite values (J_xx, J_yy, J_zz) >= 0 in kg·m²,"
                f" shape (3,); got {self.inertia!r}"
            )
        object.__setattr__(self, "inertia", frozen_array(inertia))


@value_object
@dataclass(frozen=True)
class BeamModel:
    """A free-free Euler–Bernoulli beam along body x, from station-wise distributions (SI).

    Parameters
    ----------
    x : array_like, shape (n_nodes,)
        Node stations, m, body frame (x forward), n_nodes ≥ 2. Give them strictly increasing or
        strictly decreasing (e.g. listed nose to tail); element ``e`` joins the ``e``-th and
        ``e+1``-th given nodes. The model stores the nodes **ascending** and reverses the element
        arrays with them when needed.
    mass_per_length : array_like, shape (n_elements,) or scalar
        Distributed mass of each element, kg/m (> 0; consistent mass matrix). A scalar applies to
        every element.
    ei_y : array_like, shape (n_elements,) or scalar
        Bending stiffness E·I_yy, N·m², for bending in the **x–z (pitch) plane** (deflection
        t_z, rotation r_y). > 0.
    ei_z : array_like, shape (n_elements,) or scalar, optional
        Bending stiffness E·I_zz, N·m², for bending in the **x–y (yaw) plane** (deflection t_y,
        rotation r_z). > 0. None (default) means equal to ``ei_y`` (axisymmetric stiffness).
    point_masses : sequence of PointMass, keyword-only
        Lumped masses at nodes; several at one node add up.
    roll_inertia_per_length : array_like, shape (n_elements,) or scalar, keyword-only, optional
        Polar mass moment of inertia per length, kg·m²/m (≥ 0), used only for I_xx in
        :func:`mass_properties`. None (default): zero, so I_xx comes from point masses alone.
    name : str, keyword-only
        Label for messages.

    Attributes
    ----------
    n_nodes, n_elements : int
    lengths : ndarray, shape (n_elements,)
        Element lengths, m.
    point_nodes : ndarray of int, shape (n_point_masses,)
        Node index (into the ascending :attr:`x`) of each entry of :attr:`point_masses`.
    """

    x: np.ndarray
    mass_per_length: np.ndarray
    ei_y: np.ndarray
    ei_z: np.ndarray | None = None
    _: KW_ONLY
    point_masses: tuple[PointMass, ...] = ()
    roll_inertia_per_length: np.ndarray | None = None
    name: str = ""
    point_nodes: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        label = f"beam {self.name!r}" if self.name else "beam"
        x = np.asarray(self.x, dtype=float)
        if x.ndim != 1 or x.size < 2 or not np.all(np.isfinite(x)):
            raise ModelError(
                f"{label}: x must be a 1-D array of at least 2 finite node stations in m,"
                f" shape (n_nodes,); got shape {x.shape}"
            )
        dx = np.diff(x)
        if np.all(dx > 0.0):
            order = slice(None)
        elif np.all(dx < 0.0):
            order = slice(None, None, -1)
        else:
            raise ModelError(
                f"{label}: node stations x (m) must be strictly increasing or strictly decreasing"
                " (no repeats); got " + np.array2string(x, precision=6, threshold=20)
            )
        n_el = x.size - 1
        object.__setattr__(self, "x", frozen_array(x[order]))

        def per_element(value, key, unit, *, allow_zero=False):
            arr = np.asarray(value, dtype=float)
            if arr.ndim == 0:
                arr = np.full(n_el, float(arr))
            if arr.shape != (n_el,):
                raise ModelError(
                    f"{label}: {key} must be a scalar or have shape (n_elements,) = ({n_el},)"
                    f" for {n_el + 1} nodes, in {unit}; got shape {arr.shape}"
                )
            bad = ~np.isfinite(arr) | ((arr < 0.0) if allow_zero else (arr <= 0.0))
            if np.any(bad):
                first = int(np.flatnonzero(bad)[0])
                rule = ">= 0" if allow_zero else "> 0"
                raise ModelError(
                    f"{label}: {key} must be finite and {rule} {unit}; element {first} (as given)"
                    f" has {arr[first]!r}"
                )
            return frozen_array(arr[order])

        object.__setattr__(
            self, "mass_per_length", per_element(self.mass_per_length, "mass_per_length", "kg/m")
        )
        object.__setattr__(self, "ei_y", per_element(self.ei_y, "ei_y", "N·m²"))
        ei_z = self.ei_y if self.ei_z is None else per_element(self.ei_z, "ei_z", "N·m²")
        object.__setattr__(self, "ei_z", ei_z)
        roll = 0.0 if self.roll_inertia_per_length is None else self.roll_inertia_per_length
        object.__setattr__(
            self,
            "roll_inertia_per_length",
            per_element(roll, "roll_inertia_per_length", "kg·m²/m", allow_zero=True),
        )

        points = tuple(self.point_masses)
        for p in points:
            if not isinstance(p, PointMass):
                raise ModelError(
                    f"{label}: point_masses must be PointMass objects; got {type(p).__name__}"
                )
        object.__setattr__(self, "point_masses", points)
        object.__setattr__(self, "point_nodes", self._locate(points, label))

    def _locate(self, points: tuple[PointMass, ...], label: str) -> np.ndarray:
        """Node index of each point mass (ModelError when a point mass is not at a node)."""
        x = self.x
        tol = _NODE_RTOL * (x[-1] - x[0])
        nodes = np.empty(len(points), dtype=int)
        for i, p in enumerate(points):
            j = int(np.argmin(np.abs(x - p.x)))
            if abs(x[j] - p.x) > tol:
                what = f"point mass {p.name!r}" if p.name else f"point mass {i}"
                raise ModelError(
                    f"{label}: {what} at x = {p.x:g} m is not at a node (nearest node"
                    f" x = {x[j]:g} m); add a node at its station"
                )
            nodes[i] = j
        return frozen_array(nodes, dtype=int)

    @classmethod
    def uniform(
        cls,
        length: float,
        *,
        n_elements: int,
        mass_per_length: float,
        ei_y: float,
        ei_z: float | None = None,
        x_start: float = 0.0,
        point_masses: tuple[PointMass, ...] = (),
        name: str = "",
    ) -> BeamModel:
        """A uniform beam, ``length`` m forward of ``x_start`` m, in ``n_elements`` equal parts."""
        if not (np.isfinite(length) and length > 0.0):
            raise ModelError(f"uniform beam: length must be finite and > 0 m; got {length!r}")
        if int(n_elements) != n_elements or n_elements < 1:
            raise ModelError(
                f"uniform beam: n_elements must be an integer >= 1; got {n_elements!r}"
            )
        x = x_start + np.linspace(0.0, length, int(n_elements) + 1)
        return cls(x, mass_per_length, ei_y, ei_z, point_masses=point_masses, name=name)

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.x.size)

    @property
    def n_elements(self) -> int:
        """Number of elements (n_nodes − 1)."""
        return int(self.x.size - 1)

    @property
    def lengths(self) -> np.ndarray:
        """Element lengths, m, shape (n_elements,)."""
        return frozen_array(np.diff(self.x))

    @property
    def length(self) -> float:
        """Overall length x_max − x_min, m."""
        return float(self.x[-1] - self.x[0])

    @property
    def label(self) -> str:
        """``"beam 'name'"`` (or ``"beam"``), for messages."""
        return f"beam {self.name!r}" if self.name else "beam"


def mass_properties(beam: BeamModel) -> MassProperties:
    """Mass, c.g. and inertia about the c.g. of a beam (distributed plus point masses).

    Parameters
    ----------
    beam : BeamModel

    Returns
    -------
    MassProperties
        ``mass`` kg; ``cg`` (3,) m, body frame, ``(x_cg, 0, 0)``; ``inertia`` (3, 3) kg·m² about
        the c.g., diagonal ``(I_xx, I_yy, I_zz)`` (formulas in the module docstring).
    """
    x = beam.x
    xa, xb = x[:-1], x[1:]
    m_el = beam.mass_per_length
    pm = np.array([p.mass for p in beam.point_masses], dtype=float)
    px = x[beam.point_nodes] if pm.size else np.zeros(0)
    pj = np.array([p.inertia for p in beam.point_masses], dtype=float).reshape(-1, 3)

    mass = float(np.sum(m_el * (xb - xa)) + np.sum(pm))
    x_cg = float((np.sum(m_el * (xb**2 - xa**2) / 2.0) + np.sum(pm * px)) / mass)
    lateral = float(
        np.sum(m_el * ((xb - x_cg) ** 3 - (xa - x_cg) ** 3) / 3.0) + np.sum(pm * (px - x_cg) ** 2)
    )
    i_xx = float(np.sum(beam.roll_inertia_per_length * (xb - xa)) + np.sum(pj[:, 0]))
    i_yy = lateral + float(np.sum(pj[:, 1]))
    i_zz = lateral + float(np.sum(pj[:, 2]))
    return MassProperties(
        mass=mass, cg=np.array([x_cg, 0.0, 0.0]), inertia=np.diag([i_xx, i_yy, i_zz])
    )


def _finite_scalar(value: object, what: str, unit: str) -> float:
    try:
        out = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ModelError(f"{what} must be a finite number in {unit}; got {value!r}") from None
    if not np.isfinite(out):
        raise ModelError(f"{what} must be a finite number in {unit}; got {value!r}")
    return out
