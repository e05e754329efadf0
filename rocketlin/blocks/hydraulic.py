"""Hydraulic TVC actuator for the torque-driven formulation (nozzle angle is a plant state).

Lumped rotary model, every quantity referred to the gimbal axis (torques N·m, angles rad,
stiffnesses N·m/rad; a linear ram of area A_p on lever arm r contributes K = k·r²). The load
chain from the vehicle structure to the nozzle is

    structure ─ backup K_b ─ cylinder ─ oil column K_o ─ piston ─ rod K_r ─ nozzle (δ, I_eg)

and the piston is massless, so one torque T passes through the whole chain (T > 0 drives δ
positive). Let x_c be the cylinder deflection and x_p the piston position (angular equivalents):

- backup structure: x_c = −T/K_b; rod: δ = x_p − T/K_r, so the ram extension the position
  transducer measures is ``x_m = x_p − x_c = δ + T/K_s`` with 1/K_s = 1/K_r + 1/K_b;
- oil column (compressibility, leakage c_L): ``Ṫ = K_o(q − ẋ_m) − K_o c_L T`` where q is the
  valve flow as an equivalent ram rate (rad/s). Substituting ẋ_m = δ̇ + Ṫ/K_s:

      Ṫ = K_eff (q − δ̇ − c_L T),   1/K_eff = 1/K_o + 1/K_r + 1/K_b

  (the series stiffness of oil, rod and backup structure; docs/theory/blocks.md);
- servo valve, first order: ``q̇ = ω_v (K_L e − q)``, K_L the position-loop gain (1/s);
- position loop with load-torque (pressure) feedback:
  ``e = δ_c − x_fb − k_T·T_f``, x_fb = x_m (``position_feedback='ram'``, the transducer on
  the ram) or δ (``'nozzle'``); T_f = T (static pressure feedback) or its washout
  ``s/(s + ω_pf)·T`` when ``pressure_feedback_bandwidth`` ω_pf is given (dynamic pressure
  feedback, which damps the load resonance without losing static stiffness).

With the valve blocked (q = 0), no leakage and the nozzle a pure inertia, I_eg δ̈ = T and
Ṫ = −K_eff δ̇ give the **load resonance** ω_L = √(K_eff/I_eg). With stiff oil and structure and
a fast valve the block reduces to the first-order position loop δ̇ = K_L(δ_c − δ).

Block signals, channel ``ch``: inputs ``cmd.{ch}`` (rad), ``tvc.{ch}.delta`` (rad),
``tvc.{ch}.delta_dot`` (rad/s) from the plant; output ``tvc.{ch}.torque`` (N·m) to the plant.
States ``act.{ch}.valve`` (q, rad/s), ``act.{ch}.torque`` (T, N·m) and, with dynamic pressure
feedback, ``act.{ch}.pressure_washout`` (N·m). The valve, oil-column and load equations are the
classical linearised electro-hydraulic servo model (Merritt, *Hydraulic Control Systems*, Wiley
1967), reduced here to the gimbal axis with the series compliances (docs/theory/blocks.md) list.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Literal

import numpy as np

from .._frozen import value_object
from ..errors import ModelError
from ..linsys import LinearSystem
from ._realize import check_nonnegative, check_positive

__all__ = ["HydraulicParameters", "hydraulic_actuator"]


@value_object
@dataclass(frozen=True, kw_only=True)
class HydraulicParameters:
    """Parameters of the hydraulic actuator, SI, referred to the gimbal axis.

    Parameters
    ----------
    servo_bandwidth : float
        ω_v, servo-valve bandwidth, rad/s.
    loop_gain : float
        K_L, position-loop gain, 1/s (no-load ram rate per rad of error).
    oil_stiffness : float
        K_o, oil-column stiffness, N·m/rad.
    rod_stiffness, backup_stiffness : float
        K_r and K_b, N·m/rad; ``inf`` for rigid.
    load_feedback : float
        k_T, load-torque (pressure) feedback gain, rad/(N·m).
    pressure_feedback_bandwidth : float or None
        ω_pf, rad/s, washout corner of dynamic pressure feedback; None for static feedback.
    leakage : float
        c_L, leakage flow per torque as an equivalent ram rate, rad/(N·m·s).
    position_feedback : {"ram", "nozzle"}
        Where the position loop measures: ram extension δ + T/K_s, or the nozzle angle δ.
    """

    servo_bandwidth: float
    loop_gain: float
    oil_stiffness: float
    rod_stiffness: float = float("inf")
    backup_stiffness: float = float("inf")
    load_feedback: float = 0.0
    pressure_feedback_bandwidth: float | None = None
    leakage: float = 0.0
    position_feedback: Literal["ram", "nozzle"] = "ram"

    def __post_init__(self) -> None:
        for key, unit in (
            ("servo_bandwidth", "rad/s"),
            ("loop_gain", "1/s"),
            ("oil_stiffness", "N·m/rad"),
        ):
            object.__setattr__(self, key, check_positive(getattr(self, key), key, unit))
        for key in ("rod_stiffness", "backup_stiffness"):
            v = float(getattr(self, key))
            if not v > 0.0:
                raise ModelError(f"{key} must be > 0 N·m/rad (inf for rigid); got {v!r}")
            object.__setattr__(self, key, v)
        object.__setattr__(
            self,
            "load_feedback",
            check_nonnegative(self.load_feedback, "load_feedback", "rad/(N·m)"),
        )
        object.__setattr__(
            self, "leakage", check_nonnegative(self.leakage, "leakage", "rad/(N·m·s)")
        )
        if self.pressure_feedback_bandwidth is not None:
            object.__setattr__(
                self,
                "pressure_feedback_bandwidth",
                check_positive(
                    self.pressure_feedback_bandwidth, "pressure_feedback_bandwidth", "rad/s"
                ),
            )
        if self.position_feedback not in ("ram", "nozzle"):
            raise ModelError(
                f"position_feedback must be 'ram' or 'nozzle'; got {self.position_feedback!r}"
            )

    @classmethod
    def from_mapping(cls, params: Mapping[str, object]) -> HydraulicParameters:
        """Build from :attr:`ActuatorSpec.hydraulic`; unknown keys raise a ModelError."""
        known = {f.name for f in fields(cls)}
        extra = sorted(set(params) - known)
        if extra:
            raise ModelError(
                f"unknown hydraulic actuator parameters {extra}; known: {sorted(known)}"
            )
        missing = sorted(
            k for k in ("servo_bandwidth", "loop_gain", "oil_stiffness") if k not in params
        )
        if missing:
            raise ModelError(f"hydraulic actuator needs parameters {missing}")
        return cls(**params)

    @property
    def structural_compliance(self) -> float:
        """1/K_s = 1/K_r + 1/K_b, rad/(N·m) (0 when rod and backup structure are rigid)."""
        return 1.0 / self.rod_stiffness + 1.0 / self.backup_stiffness

    @property
    def structural_stiffness(self) -> float:
        """K_s, series stiffness of rod and backup structure, N·m/rad (inf when both rigid)."""
        c = self.structural_compliance
        return float("inf") if c == 0.0 else 1.0 / c

    @property
    def effective_stiffness(self) -> float:
        """K_eff = 1/(1/K_o + 1/K_r + 1/K_b), N·m/rad."""
        return 1.0 / (1.0 / self.oil_stiffness + self.structural_compliance)

    def load_resonance(self, inertia_gimbal: float) -> float:
        """ω_L = √(K_eff/I_eg), rad/s, for a nozzle inertia I_eg (kg·m²) about the gimbal."""
        i_eg = check_positive(inertia_gimbal, "inertia_gimbal", "kg·m²")
        return float(np.sqrt(self.effective_stiffness / i_eg))


def hydraulic_actuator(params: HydraulicParameters, *, channel: str = "pitch") -> LinearSystem:
    """The torque-producing hydraulic actuator block (equations in the module docstring).

    Parameters
    ----------
    params : HydraulicParameters
    channel : str
        ``'pitch'``, ``'yaw'`` or ``'{engine}.{pitch|yaw}'``.

    Returns
    -------
    LinearSystem
        Inputs ``cmd.{ch}``, ``tvc.{ch}.delta``, ``tvc.{ch}.delta_dot``; output
        ``tvc.{ch}.torque``; 2 or 3 states.
    """
    if not channel or not isinstance(channel, str):
        raise ModelError(f"actuator channel must be a non-empty string; got {channel!r}")
    wv, kl, keff = params.servo_bandwidth, params.loop_gain, params.effective_stiffness
    ct = params.structural_compliance if params.position_feedback == "ram" else 0.0
    kt, cl = params.load_feedback, params.leakage
    dyn = params.pressure_feedback_bandwidth is not None
    n = 3 if dyn else 2
    # states: q, T[, w]; e = cmd − δ − (ct + kt)·T + kt·w
    A = np.zeros((n, n))
    B = np.zeros((n, 3))  # inputs: cmd, δ, δ̇
    A[0, 0] = -wv
    A[0, 1] = -wv * kl * (ct + kt)
    B[0, :2] = wv * kl, -wv * kl
    A[1, 0] = keff
    A[1, 1] = -keff * cl
    B[1, 2] = -keff
    states = [f"act.{channel}.valve", f"act.{channel}.torque"]
    if dyn:
        wpf = params.pressure_feedback_bandwidth
        A[0, 2] = wv * kl * kt
        A[2, 1], A[2, 2] = wpf, -wpf
        states.append(f"act.{channel}.pressure_washout")
    C = np.zeros((1, n))
    C[0, 1] = 1.0
    tvc = f"tvc.{channel}"
    return LinearSystem(
        A,
        B,
        C,
        np.zeros((1, 3)),
        tuple(states),
        (f"cmd.{channel}", f"{tvc}.delta", f"{tvc}.delta_dot"),
        (f"{tvc}.torque",),
        name=f"act.{channel}",
    )
