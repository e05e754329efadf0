"""A small planar (pitch) lumped-mass Euler–Bernoulli beam, for integrated/reduced-body tests.

Nodes at stations ``x_i`` (m, forward from the tail); DOFs per node: planar "up" displacement
``w`` (m) and slope ``θ = dw/dx`` (rad). Cubic beam elements give the stiffness; masses are lumped
(translational mass and rotary inertia per node). Modes of ``K φ = ω² M φ`` come from
``scipy.linalg.eigh``, which returns them mass-normalised (φᵀ M φ = 1). Body-frame DOFs follow
the pitch convention ``tz = −w``, ``ry = θ``.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla


def beam_stiffness(xs: np.ndarray, ei: float) -> np.ndarray:
    """Global stiffness (2n, 2n) of a uniform beam through nodes ``xs`` (m), EI in N·m²."""
    n = len(xs)
    k = np.zeros((2 * n, 2 * n))
    for e in range(n - 1):
        h = xs[e + 1] - xs[e]
        ke = (
            ei
            / h**3
            * np.array(
                [
                    [12, 6 * h, -12, 6 * h],
                    [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                    [-12, -6 * h, 12, -6 * h],
                    [6 * h, 2 * h * h, -6 * h, 4 * h * h],
                ]
            )
        )
        idx = np.arange(2 * e, 2 * e + 4)
        k[np.ix_(idx, idx)] += ke
    return k


def lumped_mass(masses: np.ndarray, rotary: np.ndarray) -> np.ndarray:
    """Diagonal mass matrix (2n, 2n) from nodal masses (kg) and rotary inertias (kg·m²)."""
    return np.diag(np.ravel(np.column_stack([masses, rotary])))


def add_rigid_offset_body(m_mat, node, mass, offset, inertia_cg):
    """Add a rigid body attached at ``node`` with its c.g. ``offset`` m forward (negative: aft).

    Its c.g. moves by ``w + offset·θ`` and turns by ``θ``; kinetic-energy matrix
    ``mass·vvᵀ + inertia·eeᵀ`` with ``v = (1, offset)``, ``e = (0, 1)``.
    """
    out = m_mat.copy()
    idx = [2 * node, 2 * node + 1]
    v = np.array([1.0, offset])
    out[np.ix_(idx, idx)] += mass * np.outer(v, v) + inertia_cg * np.diag([0.0, 1.0])
    return out


def free_free_modes(k_mat, m_mat, n_rigid: int = 2):
    """(ω (k,), shapes (2n, k)) of the flexible modes, mass-normalised, ascending."""
    lam, vec = sla.eigh(k_mat, m_mat)
    lam, vec = lam[n_rigid:], vec[:, n_rigid:]
    return np.sqrt(lam), vec


def rigid_properties(xs, m_mat):
    """Mass, c.g. x and pitch inertia about the c.g. of a beam mass matrix (rigid-mode energy)."""
    n = len(xs)
    trans = np.zeros(2 * n)
    trans[0::2] = 1.0
    mass = trans @ m_mat @ trans
    first = trans @ m_mat @ _rotation(xs, 0.0)
    cg = first / mass
    rot = _rotation(xs, cg)
    return mass, cg, rot @ m_mat @ rot


def _rotation(xs, about):
    n = len(xs)
    r = np.zeros(2 * n)
    r[0::2] = np.asarray(xs) - about
    r[1::2] = 1.0
    return r
