"""Cubic Hermite (Euler–Bernoulli) beam element: matrices and shape functions for one plane.

Element of length ``h`` between nodes a and b, local coordinate ξ = (x − x_a)/h ∈ [0, 1], nodal
degrees of freedom ``(w_a, w'_a, w_b, w'_b)`` with w the lateral deflection in the plane and
w' = dw/dx its slope. The deflection is interpolated by the cubic Hermite polynomials

    N1 = 1 − 3ξ² + 2ξ³,   N2 = h(ξ − 2ξ² + ξ³),   N3 = 3ξ² − 2ξ³,   N4 = h(ξ³ − ξ²),

so that w and w' are continuous between elements. With constant bending stiffness EI and mass per
length m on the element, the strain and kinetic energies ½∫EI (w'')² dx and ½∫m ẇ² dx give the
element stiffness and consistent mass matrices

    K = EI/h³ [[12, 6h, −12, 6h], [6h, 4h², −6h, 2h²], [−12, −6h, 12, −6h], [6h, 2h², −6h, 4h²]]
    M = m h/420 [[156, 22h, 54, −13h], [22h, 4h², 13h, −3h²], [54, 13h, 156, −22h],
                 [−13h, −3h², −22h, 4h²]]

(integrals of N_i'' N_j'' and N_i N_j; e.g. Przemieniecki, *Theory of Matrix Structural Analysis*,
1968, ch. 5 and 11; Cook et al., *Concepts and Applications of Finite Element Analysis*). Both are
exact for a rigid-body motion w = a + b·x, which the tests use to check mass properties against
the assembled mass matrix. Rotary inertia and shear deformation of the cross-section are ignored
(Euler–Bernoulli).
"""

from __future__ import annotations

import numpy as np


def element_stiffness(ei: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Element stiffness matrices, shape (n_elements, 4, 4), for EI (N·m²) and lengths h (m)."""
    h = np.asarray(h, dtype=float)
    c = np.asarray(ei, dtype=float) / h**3
    k = np.empty((h.size, 4, 4))
    h2 = h * h
    rows = (
        (12.0, 6.0 * h, -12.0, 6.0 * h),
        (6.0 * h, 4.0 * h2, -6.0 * h, 2.0 * h2),
        (-12.0, -6.0 * h, 12.0, -6.0 * h),
        (6.0 * h, 2.0 * h2, -6.0 * h, 4.0 * h2),
    )
    for i, row in enumerate(rows):
        for j, value in enumerate(row):
            k[:, i, j] = c * value
    return k


def element_mass(mass_per_length: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Consistent element mass matrices, shape (n_elements, 4, 4), for m (kg/m) and h (m)."""
    h = np.asarray(h, dtype=float)
    c = np.asarray(mass_per_length, dtype=float) * h / 420.0
    m = np.empty((h.size, 4, 4))
    h2 = h * h
    rows = (
        (156.0, 22.0 * h, 54.0, -13.0 * h),
        (22.0 * h, 4.0 * h2, 13.0 * h, -3.0 * h2),
        (54.0, 13.0 * h, 156.0, -22.0 * h),
        (-13.0 * h, -3.0 * h2, -22.0 * h, 4.0 * h2),
    )
    for i, row in enumerate(rows):
        for j, value in enumerate(row):
            m[:, i, j] = c * value
    return m


def shape_functions(xi: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hermite shape functions and their x-derivatives at local coordinates ``xi``.

    Parameters
    ----------
    xi : ndarray, shape (n,)
        Local coordinates in [0, 1].
    h : ndarray, shape (n,)
        Length of the element each point lies in, m.

    Returns
    -------
    n : ndarray, shape (n, 4)
        N1..N4 (deflection from ``(w_a, w'_a, w_b, w'_b)``).
    dn : ndarray, shape (n, 4)
        dN/dx (slope from the same nodal values), 1/m for N1, N3 and dimensionless for N2, N4.
    """
    xi = np.asarray(xi, dtype=float)
    h = np.asarray(h, dtype=float)
    xi2 = xi * xi
    xi3 = xi2 * xi
    n = np.stack(
        (
            1.0 - 3.0 * xi2 + 2.0 * xi3,
            h * (xi - 2.0 * xi2 + xi3),
            3.0 * xi2 - 2.0 * xi3,
            h * (xi3 - xi2),
        ),
        axis=-1,
    )
    dn = np.stack(
        (
            (6.0 * xi2 - 6.0 * xi) / h,
            1.0 - 4.0 * xi + 3.0 * xi2,
            (6.0 * xi - 6.0 * xi2) / h,
            3.0 * xi2 - 2.0 * xi,
        ),
        axis=-1,
    )
    return n, dn
