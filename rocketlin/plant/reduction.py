"""Model reductions of a plant: mode truncation and static residualisation, with maps back.

Both act on the generalised coordinates of a :class:`~rocketlin.plant.model.PlantModel`, keep
the rigid, slosh and engine coordinates and the bending modes selected (lowest frequencies first,
by count and/or by a frequency limit), and return a :class:`Reduction`: the new plant and the
linear map back to the original states, ``x ≈ T x_r + R u`` (the pattern of cvxpy's reductions:
apply, then invert).

- **Truncation** deletes the other mode coordinates (their rows and columns in M, C, K, B and the
  output maps). ``T`` is a selection, ``R = 0``.
- **Static residualisation** (mode acceleration) keeps the removed modes' static response. With
  ``k`` kept and ``r`` removed coordinates, neglecting the inertia and damping forces of ``r``
  itself (but keeping the velocity coupling of ``k`` into ``r``, e.g. the aerodynamic ``ż/V``),

      q_r = K_rr⁻¹ (B_r u − K_rk q_k − C_rk q̇_k)
      K' = K_kk − K_kr X,  C' = C_kk − K_kr Z,  B' = B_k − K_kr Y
      C_q' = C_q,k − C_q,r X,  C_v' = C_v,k − C_v,r X − C_q,r Z,  C_a' = C_a,k − C_a,r X,
      D' = D + C_q,r Y            (X = K_rr⁻¹ K_rk, Z = K_rr⁻¹ C_rk, Y = K_rr⁻¹ B_r)

  At steady state (q̈ = 0, q̇ zero except for cyclic coordinates such as the drift velocity)
  the reduced model solves exactly the equations of the full one, so the DC gain is kept
  exactly (tested). The map back is ``q_r = −X q_k − Z q̇_k + Y u``, ``q̇_r = −X q̇_k``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .._frozen import frozen_array, value_object
from ..errors import ModelError
from .model import PlantModel

__all__ = ["Reduction", "truncate_modes", "residualize_modes"]


@value_object
@dataclass(frozen=True)
class Reduction:
    """A reduced plant and the map back to the states of the original one.

    Parameters
    ----------
    model : PlantModel
        The reduced plant.
    original_states : tuple of str
        States of the original plant (length N).
    T : ndarray, shape (N, n)
        Map from reduced states to original states.
    R : ndarray, shape (N, m)
        Map from the inputs to original states (static residualisation; zero for truncation).
    removed : tuple of str
        Coordinates removed.
    method : {"truncation", "residualisation"}
    """

    model: PlantModel
    original_states: tuple[str, ...]
    T: np.ndarray
    R: np.ndarray
    removed: tuple[str, ...]
    method: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "T", frozen_array(self.T))
        object.__setattr__(self, "R", frozen_array(self.R))
        object.__setattr__(self, "original_states", tuple(self.original_states))
        object.__setattr__(self, "removed", tuple(self.removed))

    def to_original(self, x: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
        """Original states (..., N) from reduced states ``x`` (..., n) and inputs ``u`` (..., m)."""
        out = np.asarray(x, dtype=float) @ self.T.T
        if u is not None:
            out = out + np.asarray(u, dtype=float) @ self.R.T
        return out


def _split(plant: PlantModel, count: int | None, max_frequency: float | None):
    if count is None and max_frequency is None:
        raise ModelError("mode reduction: give count= (modes kept) and/or max_frequency= (rad/s)")
    if count is not None and (int(count) != count or count < 0):
        raise ModelError(f"mode reduction: count must be an integer ≥ 0, got {count!r}")
    modes = [c for c, k in zip(plant.coordinates, plant.kinds, strict=True) if k == "mode"]
    modes.sort(key=lambda c: plant.mode_frequencies[c])
    kept_modes = modes
    if max_frequency is not None:
        kept_modes = [c for c in kept_modes if plant.mode_frequencies[c] <= max_frequency]
    if count is not None:
        kept_modes = kept_modes[: int(count)]
    drop = set(modes) - set(kept_modes)
    keep = [i for i, c in enumerate(plant.coordinates) if c not in drop]
    rem = [i for i, c in enumerate(plant.coordinates) if c in drop]
    return np.array(keep, dtype=int), np.array(rem, dtype=int)


def _reduced_plant(plant: PlantModel, keep, *, M, C, K, B, Cq, Cv, Ca, D) -> PlantModel:
    coords = tuple(plant.coordinates[i] for i in keep)
    return replace(
        plant,
        coordinates=coords,
        kinds=tuple(plant.kinds[i] for i in keep),
        M=M,
        C=C,
        K=K,
        B=B,
        Cq=Cq,
        Cv=Cv,
        Ca=Ca,
        D=D,
        mode_frequencies={c: f for c, f in plant.mode_frequencies.items() if c in coords},
    )


def _state_map(n: int, keep: np.ndarray, rem: np.ndarray, x_rk: np.ndarray) -> np.ndarray:
    t = np.zeros((2 * n, 2 * keep.size))
    for j, i in enumerate(keep):
        t[i, j] = 1.0
        t[n + i, keep.size + j] = 1.0
    if rem.size:
        t[np.ix_(rem, np.arange(keep.size))] = -x_rk
        t[np.ix_(n + rem, keep.size + np.arange(keep.size))] = -x_rk
    return t


def truncate_modes(
    plant: PlantModel, *, count: int | None = None, max_frequency: float | None = None
) -> Reduction:
    """Keep the ``count`` lowest modes and/or those with ω ≤ ``max_frequency`` (rad/s).

    Parameters
    ----------
    plant : PlantModel
        The full plant.
    count : int or None
        Number of lowest-frequency modes kept dynamically.
    max_frequency : float or None
        Modes with ω ≤ this (rad/s) are kept dynamically.

    Returns
    -------
    Reduction
        The reduced plant and what was kept.
    """
    keep, rem = _split(plant, count, max_frequency)
    ix = np.ix_(keep, keep)
    model = _reduced_plant(
        plant,
        keep,
        M=plant.M[ix],
        C=plant.C[ix],
        K=plant.K[ix],
        B=plant.B[keep],
        Cq=plant.Cq[:, keep],
        Cv=plant.Cv[:, keep],
        Ca=plant.Ca[:, keep],
        D=plant.D,
    )
    n = len(plant.coordinates)
    t = _state_map(n, keep, rem, np.zeros((rem.size, keep.size)))
    return Reduction(
        model,
        plant.states,
        t,
        np.zeros((2 * n, len(plant.inputs))),
        tuple(plant.coordinates[i] for i in rem),
        "truncation",
    )


def residualize_modes(
    plant: PlantModel, *, count: int | None = None, max_frequency: float | None = None
) -> Reduction:
    """Keep the selected modes dynamically and the others by their static response.

    Parameters
    ----------
    plant : PlantModel
        The full plant.
    count : int or None
        Number of lowest-frequency modes kept dynamically.
    max_frequency : float or None
        Modes with ω ≤ this (rad/s) are kept dynamically.

    Returns
    -------
    Reduction
        The reduced plant and what was kept.
    """
    keep, rem = _split(plant, count, max_frequency)
    k_, r_ = keep, rem
    k_rr = plant.K[np.ix_(r_, r_)]
    try:
        solve = (
            (lambda rhs: np.linalg.solve(k_rr, rhs))
            if r_.size
            else (lambda rhs: np.zeros((0,) + rhs.shape[1:]))
        )
        x = solve(plant.K[np.ix_(r_, k_)])
        z = solve(plant.C[np.ix_(r_, k_)])
        y = solve(plant.B[r_])
    except np.linalg.LinAlgError:
        raise ModelError(
            f"plant {plant.name!r}: the stiffness of the residualised modes is singular"
        ) from None
    k_kr = plant.K[np.ix_(k_, r_)]
    model = _reduced_plant(
        plant,
        keep,
        M=plant.M[np.ix_(k_, k_)],
        C=plant.C[np.ix_(k_, k_)] - k_kr @ z,
        K=plant.K[np.ix_(k_, k_)] - k_kr @ x,
        B=plant.B[k_] - k_kr @ y,
        Cq=plant.Cq[:, k_] - plant.Cq[:, r_] @ x,
        Cv=plant.Cv[:, k_] - plant.Cv[:, r_] @ x - plant.Cq[:, r_] @ z,
        Ca=plant.Ca[:, k_] - plant.Ca[:, r_] @ x,
        D=plant.D + plant.Cq[:, r_] @ y,
    )
    n = len(plant.coordinates)
    t = _state_map(n, keep, rem, x)
    if rem.size:
        t[np.ix_(rem, keep.size + np.arange(keep.size))] = -z
    r_map = np.zeros((2 * n, len(plant.inputs)))
    r_map[rem] = y
    return Reduction(
        model, plant.states, t, r_map, tuple(plant.coordinates[i] for i in rem), "residualisation"
    )
