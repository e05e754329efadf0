"""The TVC actuator with its rate and position limits as real nonlinearities (time domain).

The linear actuator models of :mod:`rocketlin.blocks.actuators` become, with limits:

- **command limiter**: the command is clipped to the position limit, v_P = sat_P(v);
- **second order** ω_a²/(s² + 2ζ_aω_a s + ω_a²), states δ and r = δ̇:
  ṙ = ω_a²(v_P − δ) − 2ζ_aω_a r, δ̇ = r; the **rate limit** R clamps r to [−R, R] and stops
  its integration while it presses on the limit (a clamped integrator, no wind-up), so δ̈ = ṙ
  or 0 there; the **position limit** P is a hard stop: δ stays in [−P, P] and r is zeroed while
  it pushes outward;
- **third order**: a servo-valve lag ẋ_p = p(v_P − x_p) drives the second-order part;
- **first order** ω_a/(s + ω_a): δ̇ = sat_R(ω_a(v_P − δ)); it gives no δ̈ (not proper), so it
  serves only plants without engine-inertia inputs.

Within the limits the model is the linear block exactly. It is integrated by the classical
fourth-order Runge–Kutta method with the command linear over each step; the limits are enforced
on the stage derivatives and on the result of each step. Describing-function gain reduction of
the same limits (frequency domain) is :mod:`rocketlin.blocks.describing` (saturation and rate
limiting as treated by Gelb & Vander Velde, *Multiple-Input Describing Functions and Nonlinear
System Design*, 1968).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._frozen import value_object
from ..errors import ModelError
from ..vehicle.model import ActuatorSpec

__all__ = ["LimitedActuator"]


@value_object
@dataclass(frozen=True, kw_only=True)
class LimitedActuator:
    """A prescribed-motion TVC actuator with optional rate and position limits.

    Parameters
    ----------
    model : {"first_order", "second_order", "third_order"}
    bandwidth : float
        ω_a, rad/s.
    damping : float
        ζ_a, dimensionless damping ratio (second and third order).
    pole : float or None
        Servo-valve pole p, rad/s (third order).
    rate_limit : float or None
        R, rad/s (None: no limit).
    position_limit : float or None
        P, rad (None: no limit).
    """

    model: str = "second_order"
    bandwidth: float = 60.0
    damping: float = 0.6
    pole: float | None = None
    rate_limit: float | None = None
    position_limit: float | None = None

    def __post_init__(self) -> None:
        if self.model not in ("first_order", "second_order", "third_order"):
            raise ModelError(
                f"time-domain actuator: model {self.model!r} is not supported; expected "
                "'first_order', 'second_order' or 'third_order' (the hydraulic, torque-driven "
                "formulation has no time-domain model yet)"
            )
        if not self.bandwidth > 0:
            raise ModelError(f"actuator bandwidth must be > 0 rad/s, got {self.bandwidth!r}")
        if self.model == "third_order" and not (self.pole and self.pole > 0):
            raise ModelError("third-order actuator needs its servo-valve pole > 0 rad/s")
        for name in ("rate_limit", "position_limit"):
            value = getattr(self, name)
            if value is not None and not value > 0:
                raise ModelError(f"actuator {name} must be > 0 (rad/s, rad) or None, got {value!r}")
            if value is not None:
                object.__setattr__(self, name, float(value))

    @classmethod
    def from_spec(
        cls, spec: ActuatorSpec, *, limits: bool = True, position_limit: float | None = None
    ) -> LimitedActuator:
        """From a vehicle's :class:`ActuatorSpec`; ``limits=False`` drops both limits.

        ``position_limit`` (rad) is used when the spec gives none (e.g. the engines' gimbal
        travel).
        """
        if spec.model == "hydraulic":
            raise ModelError(
                "time-domain actuator: the hydraulic (torque-driven) actuator has no "
                "time-domain model yet; simulate with a first-, second- or third-order model"
            )
        pos = spec.position_limit if spec.position_limit is not None else position_limit
        return cls(
            model=spec.model,
            bandwidth=spec.bandwidth,
            damping=spec.damping,
            pole=spec.pole,
            rate_limit=spec.rate_limit if limits else None,
            position_limit=pos if limits else None,
        )

    @property
    def n_states(self) -> int:
        """Number of states (δ; δ, r; x_p, δ, r)."""
        return {"first_order": 1, "second_order": 2, "third_order": 3}[self.model]

    @property
    def has_acceleration(self) -> bool:
        """True when the model gives δ̈ (second and third order)."""
        return self.model != "first_order"

    def initial_state(self) -> list[float]:
        """Zero state."""
        return [0.0] * self.n_states

    # ------------------------------------------------------------------ dynamics
    def _clip_command(self, v: float) -> float:
        p = self.position_limit
        return v if p is None else min(max(v, -p), p)

    def derivative(self, state: list[float], v: float) -> list[float]:
        """State derivative for command ``v`` (rad), limits applied."""
        w = self.bandwidth
        vp = self._clip_command(v)
        rl, pl = self.rate_limit, self.position_limit
        if self.model == "first_order":
            (d,) = state
            rate = w * (vp - d)
            if rl is not None:
                rate = min(max(rate, -rl), rl)
            if pl is not None and abs(d) >= pl and rate * d > 0:
                rate = 0.0
            return [rate]
        if self.model == "third_order":
            xp, d, r = state
            dxp = self.pole * (vp - xp)
            drive = xp
        else:
            d, r = state
            drive = vp
        acc = w * w * (drive - d) - 2.0 * self.damping * w * r
        if rl is not None and abs(r) >= rl and acc * r > 0:
            acc = 0.0
        rate = r
        if pl is not None and abs(d) >= pl:  # at the hard stop: no motion outward
            if r * d > 0:
                rate = 0.0
            if acc * d > 0 and r * d >= 0:
                acc = 0.0
        if self.model == "third_order":
            return [dxp, rate, acc]
        return [rate, acc]

    def _enforce(self, state: list[float]) -> list[float]:
        rl, pl = self.rate_limit, self.position_limit
        s = list(state)
        i_d = 0 if self.model != "third_order" else 1
        if self.model != "first_order":
            if rl is not None:
                s[i_d + 1] = min(max(s[i_d + 1], -rl), rl)
        if pl is not None and abs(s[i_d]) >= pl:
            s[i_d] = math.copysign(pl, s[i_d])
            if self.model != "first_order" and s[i_d + 1] * s[i_d] > 0:
                s[i_d + 1] = 0.0
        return s

    def step(self, state: list[float], v0: float, v1: float, h: float) -> list[float]:
        """One RK4 step of length ``h`` (s) with the command linear from ``v0`` to ``v1``."""
        vm = 0.5 * (v0 + v1)
        k1 = self.derivative(state, v0)
        s2 = [x + 0.5 * h * k for x, k in zip(state, k1, strict=True)]
        k2 = self.derivative(s2, vm)
        s3 = [x + 0.5 * h * k for x, k in zip(state, k2, strict=True)]
        k3 = self.derivative(s3, vm)
        s4 = [x + h * k for x, k in zip(state, k3, strict=True)]
        k4 = self.derivative(s4, v1)
        new = [
            x + h / 6.0 * (a + 2.0 * b + 2.0 * c + d)
            for x, a, b, c, d in zip(state, k1, k2, k3, k4, strict=True)
        ]
        return self._enforce(new)

    def outputs(self, state: list[float], v: float) -> tuple[float, float, float]:
        """(δ rad, δ̇ rad/s, δ̈ rad/s²) at ``state`` with command ``v``; δ̈ = 0 for first order."""
        der = self.derivative(state, v)
        if self.model == "first_order":
            return state[0], der[0], 0.0
        i_d = 0 if self.model != "third_order" else 1
        return state[i_d], der[i_d], der[i_d + 1]

    def limited(self, state: list[float], v: float) -> tuple[bool, bool]:
        """(rate limit active, position limit active) at ``state`` with command ``v``."""
        i_d = 0 if self.model != "third_order" else 1
        d = state[i_d]
        pl, rl = self.position_limit, self.rate_limit
        on_pos = pl is not None and (abs(d) >= pl * (1 - 1e-12) or abs(v) > pl)
        if self.model == "first_order":
            on_rate = rl is not None and abs(self.bandwidth * (self._clip_command(v) - d)) > rl
        else:
            on_rate = rl is not None and abs(state[i_d + 1]) >= rl * (1 - 1e-12)
        return on_rate, on_pos
