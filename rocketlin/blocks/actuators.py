"""TVC actuators for the prescribed-motion formulation: ideal, first, second and third order.

Each block takes the nozzle command ``cmd.{ch}`` (rad) and produces the engine motion the plant
needs, ``tvc.{ch}.delta`` (rad), ``tvc.{ch}.delta_dot`` (rad/s) and, where it is proper,
``tvc.{ch}.delta_ddot`` (rad/s²), so plant and actuator connect by equal names. ``ch`` is the
planar axis (``'pitch'``, ``'yaw'``) or ``'{engine}.{pitch|yaw}'`` for multi-engine plants.

Models (docs/theory/blocks.md), δ(s)/u(s):

- ideal ``1``: δ = u, no states; it offers δ only (δ̇ = u̇ is not proper). With engines that
  carry mass the plant's δ̇ and δ̈ inputs are folded into δ where that is exact
  (:func:`rocketlin.plant.fold_derivative_inputs`); it is exact only for massless engines (no
  tail-wags-dog), and the vehicle loader rejects an ideal actuator on engines with inertia.
- first order ``ω_a/(s + ω_a)``: δ̇ = ω_a(u − δ). Its δ̈ = ω_a(u̇ − δ̇) needs the command's
  derivative (direct feedthrough of s·u: not proper), so this block offers δ and δ̇ only; the
  loop assembly folds the plant's δ̈ input into its δ̇ input by an exact change of state
  (:func:`rocketlin.plant.fold_derivative_inputs`), valid for every output without direct
  feedthrough from δ̈ (all but accelerometers on vehicles whose engines carry mass).
- second order ``ω_a²/(s² + 2ζ_aω_a s + ω_a²)``: states δ, δ̇; δ̈ = ω_a²(u − δ) − 2ζ_aω_a δ̇
  has direct feedthrough ω_a² from the command (proper).
- third order: the second-order model behind an extra real pole p/(s + p) (servo-valve lag):
  ẋ_p = p(u − x_p), δ̈ = ω_a²(x_p − δ) − 2ζ_aω_a δ̇, strictly proper in all three outputs.

The hydraulic model for the torque-driven formulation is :mod:`rocketlin.blocks.hydraulic`;
:func:`actuator` dispatches on :attr:`ActuatorSpec.model`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from ..linsys import LinearSystem
from ..vehicle.model import ACTUATOR_MODELS, ActuatorSpec
from ._realize import check_positive
from .hydraulic import HydraulicParameters, hydraulic_actuator

__all__ = [
    "ACTUATOR_MODELS",
    "ideal_actuator",
    "first_order_actuator",
    "second_order_actuator",
    "third_order_actuator",
    "actuator",
]


def _names(channel: str) -> tuple[str, str, str, str]:
    if not channel or not isinstance(channel, str):
        raise ModelError(f"actuator channel must be a non-empty string; got {channel!r}")
    tvc = f"tvc.{channel}"
    return f"cmd.{channel}", f"{tvc}.delta", f"{tvc}.delta_dot", f"{tvc}.delta_ddot"


def ideal_actuator(*, channel: str = "pitch") -> LinearSystem:
    """δ = u: no states, output δ only.

    Parameters
    ----------
    channel : str
        ``'pitch'``, ``'yaw'`` or ``'{engine}.{pitch|yaw}'``.
    """
    cmd, d, _, _ = _names(channel)
    return LinearSystem(
        np.zeros((0, 0)),
        np.zeros((0, 1)),
        np.zeros((1, 0)),
        [[1.0]],
        (),
        (cmd,),
        (d,),
        name=f"act.{channel}",
    )


def first_order_actuator(bandwidth: float, *, channel: str = "pitch") -> LinearSystem:
    """ω_a/(s + ω_a); outputs δ and δ̇ only (δ̈ would not be proper).

    Parameters
    ----------
    bandwidth : float
        ω_a = 1/τ_a, rad/s.
    channel : str
        ``'pitch'``, ``'yaw'`` or ``'{engine}.{pitch|yaw}'``.
    """
    w = check_positive(bandwidth, "actuator bandwidth", "rad/s")
    cmd, d, dd, _ = _names(channel)
    return LinearSystem(
        [[-w]],
        [[w]],
        [[1.0], [-w]],
        [[0.0], [w]],
        (f"act.{channel}.delta",),
        (cmd,),
        (d, dd),
        name=f"act.{channel}",
    )


def second_order_actuator(
    bandwidth: float, damping: float, *, channel: str = "pitch"
) -> LinearSystem:
    """ω_a²/(s² + 2ζ_aω_a s + ω_a²); outputs δ, δ̇, δ̈.

    Parameters
    ----------
    bandwidth : float
        Natural frequency ω_a, rad/s.
    damping : float
        ζ_a (> 0), dimensionless.
    channel : str
        Channel name used in the signal and state names.
    """
    w = check_positive(bandwidth, "actuator bandwidth", "rad/s")
    z = check_positive(damping, "actuator damping", "1 (damping ratio)")
    cmd, d, dd, ddd = _names(channel)
    A = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    return LinearSystem(
        A,
        [[0.0], [w * w]],
        np.vstack([np.eye(2), A[1:]]),
        [[0.0], [0.0], [w * w]],
        (f"act.{channel}.delta", f"act.{channel}.delta_dot"),
        (cmd,),
        (d, dd, ddd),
        name=f"act.{channel}",
    )


def third_order_actuator(
    bandwidth: float, damping: float, pole: float, *, channel: str = "pitch"
) -> LinearSystem:
    """p·ω_a²/((s + p)(s² + 2ζ_aω_a s + ω_a²)); outputs δ, δ̇, δ̈ (strictly proper).

    Parameters
    ----------
    bandwidth, damping : float
        ω_a (rad/s) and ζ_a of the second-order part.
    pole : float
        p, rad/s, the extra real pole.
    channel : str
    """
    w = check_positive(bandwidth, "actuator bandwidth", "rad/s")
    z = check_positive(damping, "actuator damping", "1 (damping ratio)")
    p = check_positive(pole, "actuator third-order pole", "rad/s")
    cmd, d, dd, ddd = _names(channel)
    A = np.array([[-p, 0.0, 0.0], [0.0, 0.0, 1.0], [w * w, -w * w, -2 * z * w]])
    return LinearSystem(
        A,
        [[p], [0.0], [0.0]],
        np.vstack([np.eye(3)[1:], A[2:]]),
        np.zeros((3, 1)),
        (f"act.{channel}.pole", f"act.{channel}.delta", f"act.{channel}.delta_dot"),
        (cmd,),
        (d, dd, ddd),
        name=f"act.{channel}",
    )


def actuator(spec: ActuatorSpec, *, channel: str = "pitch") -> LinearSystem:
    """The actuator block :attr:`ActuatorSpec.model` describes, for one channel.

    ``'hydraulic'`` gives the torque-driven block of :func:`rocketlin.blocks.hydraulic_actuator`
    (parameters from :attr:`ActuatorSpec.hydraulic`, loop gain defaulting to
    :attr:`ActuatorSpec.bandwidth`).

    Parameters
    ----------
    spec : ActuatorSpec
        The vehicle's actuator: its ``model`` ('first_order', 'second_order', 'hydraulic'),
        bandwidth ω_a in rad/s, damping and limits.
    channel : {'pitch', 'yaw', 'roll'} or str
        Channel name used in the signal and state names (``tvc.{channel}.…``).

    Returns
    -------
    LinearSystem
        The actuator block of the channel (outputs δ and its derivatives, or the hydraulic
        block's outputs).
    """
    if spec.model == "ideal":
        return ideal_actuator(channel=channel)
    if spec.model == "first_order":
        return first_order_actuator(spec.bandwidth, channel=channel)
    if spec.model == "second_order":
        return second_order_actuator(spec.bandwidth, spec.damping, channel=channel)
    if spec.model == "third_order":
        if spec.pole is None:
            raise ModelError("third-order actuator needs ActuatorSpec.pole (rad/s)")
        return third_order_actuator(spec.bandwidth, spec.damping, spec.pole, channel=channel)
    if spec.model == "hydraulic":
        params = dict(spec.hydraulic)
        params.setdefault("loop_gain", spec.bandwidth)
        return hydraulic_actuator(HydraulicParameters.from_mapping(params), channel=channel)
    raise ModelError(f"unknown actuator model {spec.model!r}; expected one of {ACTUATOR_MODELS}")
