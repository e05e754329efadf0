"""Rigid mass properties of the body the mode data describe, derived from whole-vehicle totals.

A :class:`~rocketlin.vehicle.model.TimeSlice` carries the mass, c.g. and inertia of the whole
vehicle (body, engines, all propellant). A reduced-body FEM excludes the slosh masses and/or the
gimballed engines (Barrows & Orr 2021, ch. 2); its rigid properties follow by removing those
parts with the parallel-axis theorem. With ``S(r) = |r|² 1 − r rᵀ``:

    m₀ = m − Σ m_j
    m₀ c₀ = m c − Σ m_j c_j
    I₀ = [I + m S(c)] − Σ [I_j + m_j S(c_j)] − m₀ S(c₀)

(inertias about each part's own c.g.; positions in the body frame). Inertia tensors are the
tensor form ``∫ (|r|² 1 − r rᵀ) dm`` (products of inertia enter with a minus sign).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError

__all__ = ["RigidPart", "remove_parts"]


@dataclass(frozen=True)
class RigidPart:
    """Mass (kg), c.g. position (3,) m and inertia about the c.g. (3, 3) kg·m² of a part."""

    name: str
    mass: float
    cg: np.ndarray
    inertia: np.ndarray


def _s(r: np.ndarray) -> np.ndarray:
    return float(r @ r) * np.eye(3) - np.outer(r, r)


def remove_parts(
    whole: RigidPart, parts: list[RigidPart] | tuple[RigidPart, ...], *, where: str
) -> RigidPart:
    """Rigid properties of ``whole`` without ``parts``; raises ModelError if unphysical."""
    m = whole.mass - sum(p.mass for p in parts)
    if not parts:
        return whole
    if not m > 0:
        raise ModelError(
            f"{where}: removing {[p.name for p in parts]} ({sum(p.mass for p in parts):g} kg) from "
            f"the whole-vehicle mass {whole.mass:g} kg leaves {m:g} kg; the slice mass must include "
            "the slosh masses and engines"
        )
    first = whole.mass * np.asarray(whole.cg) - sum(p.mass * np.asarray(p.cg) for p in parts)
    c0 = first / m
    i_origin = np.asarray(whole.inertia) + whole.mass * _s(np.asarray(whole.cg))
    for p in parts:
        i_origin = i_origin - (np.asarray(p.inertia) + p.mass * _s(np.asarray(p.cg)))
    i0 = i_origin - m * _s(c0)
    i0 = 0.5 * (i0 + i0.T)
    if np.min(np.linalg.eigvalsh(i0)) < -1e-9 * max(np.max(np.abs(i0)), 1.0):
        raise ModelError(
            f"{where}: the inertia left after removing {[p.name for p in parts]} is not positive "
            f"semi-definite (eigenvalues {np.linalg.eigvalsh(i0)} kg·m²); check the slice inertia "
            "(kg·m², about the whole-vehicle c.g.) against the part masses and positions"
        )
    return RigidPart(f"{whole.name} without {', '.join(p.name for p in parts)}", m, c0, i0)
