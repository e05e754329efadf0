"""Axis conventions: from a file's frame (FEM frame, often x aft) to rocketlin's body frame.

rocketlin's body frame is right-handed with x forward along the vehicle axis; y and z are the
lateral axes (pitch plane = x–z plane, rotation about y; yaw plane = x–y plane, rotation about z).
A FEM frame with x aft is related to it by a proper rotation: ``diag(-1, 1, -1)`` (the z axis
flips) or ``diag(-1, -1, 1)`` (the y axis flips). The same rotation ``R`` applies to positions,
translations and rotations (both are vectors under proper rotations) and to inertia tensors as
``R I Rᵀ`` (Barrows & Orr 2021, appendix C discusses the FEM-to-dynamics conversion).

Consequence tested in the suite: for a beam along x, a translation shape φ_y and a rotation shape
σ_z satisfy σ_z = dφ_y/dx, and σ_y = −dφ_z/dx, in the body frame and in any proper frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ._frozen import value_object
from .errors import VehicleDataError

__all__ = ["Frame", "BODY_FRAME"]


@value_object
@dataclass(frozen=True)
class Frame:
    """The axis convention of a data file.

    Parameters
    ----------
    x : {"forward", "aft"}
        Direction of the file's x axis along the vehicle.
    flip : {"y", "z"} or None
        With ``x = "aft"``, the lateral axis that also reverses so the rotation stays proper.
        Must be None when ``x = "forward"``.
    """

    x: Literal["forward", "aft"] = "forward"
    flip: Literal["y", "z"] | None = None

    def __post_init__(self) -> None:
        if self.x not in ("forward", "aft"):
            raise VehicleDataError(f"frame.x: expected 'forward' or 'aft', got {self.x!r}")
        if self.x == "aft" and self.flip not in ("y", "z"):
            raise VehicleDataError(
                "frame.flip: with x = 'aft' one lateral axis must flip to keep a proper rotation;"
                f" expected 'y' or 'z', got {self.flip!r}"
            )
        if self.x == "forward" and self.flip is not None:
            raise VehicleDataError(
                f"frame.flip: must be absent when x = 'forward' (got {self.flip!r}); "
                "flipping one axis alone would make a left-handed frame"
            )

    @property
    def rotation(self) -> np.ndarray:
        """Rotation ``R`` (3×3) with ``v_body = R @ v_file`` for positions, translations, rotations."""
        if self.x == "forward":
            r = np.eye(3)
        elif self.flip == "z":
            r = np.diag([-1.0, 1.0, -1.0])
        else:
            r = np.diag([-1.0, -1.0, 1.0])
        r.setflags(write=False)
        return r

    @property
    def axial_sign(self) -> float:
        """``R[0, 0]``: +1.0 when the file's x axis points forward (as the body's), -1.0 when aft.

        Axial stations and slopes along x (a mode's rotation σ = dφ/dx) change sign with it.
        """
        return 1.0 if self.x == "forward" else -1.0

    def axial_to_body(self, x: float) -> float:
        """An axial station ``x`` of the file (length unit of the file) as a body-frame station.

        Examples
        --------
        A FEM frame with x aft: a station 12.5 m aft of the reference is at x = −12.5 m in the
        body frame (x forward), and back.

        >>> from rocketlin.frames import Frame
        >>> fem = Frame(x="aft", flip="z")
        >>> fem.axial_to_body(12.5), fem.axial_from_body(-12.5)
        (-12.5, 12.5)
        """
        return self.axial_sign * x

    def axial_from_body(self, x: float) -> float:
        """A body-frame axial station ``x`` (length unit kept) as a station of this frame."""
        return self.axial_sign * x

    def to_body(self, v: np.ndarray) -> np.ndarray:
        """Rotate vectors with a last axis of length 3 from this frame to the body frame."""
        return np.asarray(v, dtype=float) @ self.rotation.T

    def from_body(self, v: np.ndarray) -> np.ndarray:
        """Rotate vectors with a last axis of length 3 from the body frame to this frame."""
        return np.asarray(v, dtype=float) @ self.rotation

    def tensor_to_body(self, t: np.ndarray) -> np.ndarray:
        """Rotate a 3×3 tensor (inertia) to the body frame: ``R T Rᵀ``."""
        r = self.rotation
        return r @ np.asarray(t, dtype=float) @ r.T

    def tensor_from_body(self, t: np.ndarray) -> np.ndarray:
        """Rotate a 3×3 tensor from the body frame to this frame: ``Rᵀ T R``."""
        r = self.rotation
        return r.T @ np.asarray(t, dtype=float) @ r

    def shape_to_body(self, phi: np.ndarray) -> np.ndarray:
        """Rotate mode shapes of shape (..., 6, n_modes), DOFs (tx, ty, tz, rx, ry, rz)."""
        phi = np.asarray(phi, dtype=float)
        r = self.rotation
        out = np.empty_like(phi)
        out[..., 0:3, :] = np.einsum("ij,...jm->...im", r, phi[..., 0:3, :])
        out[..., 3:6, :] = np.einsum("ij,...jm->...im", r, phi[..., 3:6, :])
        return out

    def shape_from_body(self, phi: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`shape_to_body`."""
        phi = np.asarray(phi, dtype=float)
        rt = self.rotation.T
        out = np.empty_like(phi)
        out[..., 0:3, :] = np.einsum("ij,...jm->...im", rt, phi[..., 0:3, :])
        out[..., 3:6, :] = np.einsum("ij,...jm->...im", rt, phi[..., 3:6, :])
        return out


BODY_FRAME = Frame()
