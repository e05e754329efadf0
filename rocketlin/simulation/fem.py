"""FEM deliveries from the beam model: node shapes with their consistent mass matrix.

A beam FEM (:mod:`rocketlin.structures`) knows its mass, so its deliveries can be tracked with
the mass-weighted MAC (:mod:`rocketlin.vehicle.tracking`). The weight of the flattened 6-DOF
node shapes (index 6·node + dof) is assembled from the two planes' consistent mass matrices:
with the pitch-plane map w = t_z, w' = −r_y and the yaw-plane map w = t_y, w' = r_z
(:mod:`rocketlin.structures.beam_modes`), W = T_pᵀ M_p T_p + T_yᵀ M_y T_y, so that
φᵀ W φ is the modal mass (1 for mass-normalised modes). Axial and roll DOFs carry no weight
(the bending FEM has none).
"""

from __future__ import annotations

import numpy as np

from ..structures import BeamModel, BeamModes, plane_matrices
from ..vehicle.tracking import ModeDelivery

__all__ = ["beam_mass_weight", "beam_delivery"]

_PLANE_MAP = {
    "pitch": (2, 4, -1.0),
    "yaw": (1, 5, 1.0),
}  # (translation dof, rotation dof, slope sign)


def beam_mass_weight(beam: BeamModel) -> np.ndarray:
    """Mass weight of flattened node shapes, shape (6·n_nodes, 6·n_nodes), kg / kg·m / kg·m².

    Parameters
    ----------
    beam : BeamModel
        The beam (lumped and distributed masses, kg; inertias, kg·m²).

    Returns
    -------
    ndarray, shape (6·n_nodes, 6·n_nodes)
        The mass weight, kg / kg·m / kg·m².
    """
    n = beam.n_nodes
    w = np.zeros((6 * n, 6 * n))
    for plane, (it, ir, sign) in _PLANE_MAP.items():
        _k, m = plane_matrices(beam, plane)
        idx = np.empty(2 * n, dtype=int)
        idx[0::2] = 6 * np.arange(n) + it
        idx[1::2] = 6 * np.arange(n) + ir
        sgn = np.ones(2 * n)
        sgn[1::2] = sign
        w[np.ix_(idx, idx)] += m * np.outer(sgn, sgn)
    return w


def beam_delivery(
    t: float, beam: BeamModel, modes: BeamModes, *, damping: float = 0.005
) -> ModeDelivery:
    """A mass-weighted :class:`~rocketlin.vehicle.tracking.ModeDelivery` of beam modes at ``t`` (s).

    Points are the node stations x (m); labels are the FEM's (``bend<k>.<plane>``).

    Parameters
    ----------
    t : float
        Flight time, s.
    beam : BeamModel
        The beam (node stations x in m, masses in kg).
    modes : BeamModes
        Its free-free modes (frequencies rad/s, mass-normalised shapes).
    damping : float
        Modal damping ratio ζ given to every mode, dimensionless.

    Returns
    -------
    ModeDelivery
        The modes as delivered at ``t``.
    """
    return ModeDelivery.from_node_shapes(
        t,
        tuple(float(x) for x in modes.x),
        modes.shapes,
        modes.frequencies,
        labels=modes.labels,
        damping=np.full(modes.count, float(damping)),
        mass=beam_mass_weight(beam),
        source=f"beam FEM {beam.name!r}",
    )
