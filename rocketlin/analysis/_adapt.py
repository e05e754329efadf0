"""Bring a user's open loop into one form: real SISO (A, B, C, D), a sample time and a delay.

The analysis layer serves loops rocketlin did not build (architecture.md): a
:class:`rocketlin.linsys.LinearSystem`, a ``control.StateSpace`` or ``control.TransferFunction``,
or plain ``(A, B, C, D)`` arrays. This module validates them once and names what was wrong.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import AnalysisError, ModelError
from ..linsys import LinearSystem

# A discrete delay must be a whole number of samples within this relative tolerance.
_SAMPLE_TOL = 1e-9


@dataclass(frozen=True)
class _SisoArrays:
    A: np.ndarray
    b: np.ndarray  # (n,)
    c: np.ndarray  # (n,)
    d: float
    dt: float | None
    delay: float
    delay_samples: int  # τ/dt for discrete loops, 0 for continuous ones
    name: str


def as_linear_system(
    loop,
    *,
    dt: float | None = None,
    input: str | None = None,
    output: str | None = None,
) -> LinearSystem:
    """Return ``loop`` as a SISO :class:`LinearSystem` (see :func:`prepare_loop` for the forms)."""
    try:
        sys = _to_linear_system(loop, dt=dt)
    except ModelError as exc:
        raise AnalysisError(f"open loop rejected: {exc}") from exc
    if input is not None or output is not None:
        try:
            sys = sys.subsystem(
                inputs=None if input is None else [input],
                outputs=None if output is None else [output],
            )
        except ModelError as exc:
            raise AnalysisError(f"open loop rejected: {exc}") from exc
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise AnalysisError(
            f"open loop {sys.name!r} must be SISO (one input, the actuator command, and one output,"
            f" the fed-back command); got {sys.ninputs} inputs and {sys.noutputs} outputs. Pass"
            " input= and output= names to break one loop"
        )
    return sys


def siso_arrays(loop, *, delay: float = 0.0, dt: float | None = None, input=None, output=None):
    """Validated :class:`_SisoArrays` of ``loop`` with delay ``delay`` in s."""
    sys = as_linear_system(loop, dt=dt, input=input, output=output)
    try:
        delay = float(delay)
    except (TypeError, ValueError):
        raise AnalysisError(f"delay must be a number of seconds; got {delay!r}") from None
    if not np.isfinite(delay) or delay < 0:
        raise AnalysisError(f"delay must be finite and ≥ 0 s; got {delay}")
    d = float(sys.D[0, 0])
    if abs(1.0 + d) < 1e-12:
        raise AnalysisError(
            f"open loop {sys.name!r} has feedthrough D = {d}: the closed loop 1 + L is not proper"
        )
    k = 0
    if sys.dt is not None:
        ratio = delay / sys.dt
        k = int(round(ratio))
        if abs(ratio - k) > _SAMPLE_TOL * max(1.0, ratio):
            raise AnalysisError(
                f"delay {delay} s of discrete loop {sys.name!r} must be a whole number of samples"
                f" (dt = {sys.dt} s); got {ratio:.6g} samples"
            )
    elif delay > 0 and abs(d) >= 1.0:
        raise AnalysisError(
            f"open loop {sys.name!r} with delay {delay} s has |D| = {abs(d)} ≥ 1: the delayed closed"
            " loop is of neutral type (infinitely many roots near the imaginary axis)"
        )
    return _SisoArrays(
        A=np.array(sys.A, dtype=float),
        b=np.array(sys.B[:, 0], dtype=float),
        c=np.array(sys.C[0, :], dtype=float),
        d=d,
        dt=sys.dt,
        delay=delay,
        delay_samples=k,
        name=sys.name,
    )


def _to_linear_system(loop, *, dt: float | None) -> LinearSystem:
    if isinstance(loop, LinearSystem):
        if dt is not None and loop.dt != dt:
            raise AnalysisError(f"dt={dt} given for a LinearSystem whose dt is {loop.dt}")
        return loop
    if isinstance(loop, Sequence) and not isinstance(loop, str) and len(loop) == 4:
        A, B, C, D = (np.asarray(x, dtype=float) for x in loop)
        for name, x in zip("ABCD", (A, B, C, D), strict=True):
            if not np.all(np.isfinite(x)):
                raise AnalysisError(f"open loop matrix {name} contains NaN or infinite entries")
        return LinearSystem.from_arrays(A, B, C, D, dt=dt, name="loop")
    if _is_control_system(loop):
        return _from_control(loop, dt=dt)
    raise AnalysisError(
        "open loop must be a rocketlin LinearSystem, a control.StateSpace or TransferFunction, or"
        f" an (A, B, C, D) tuple of arrays; got {type(loop).__name__}"
    )


def _is_control_system(obj) -> bool:
    # Avoid importing python-control (and matplotlib) unless the object comes from it.
    return type(obj).__module__.split(".")[0] == "control"


def _from_control(sys, *, dt: float | None) -> LinearSystem:
    import control  # lazy: python-control imports matplotlib

    if isinstance(sys, control.TransferFunction):
        if sys.ninputs != 1 or sys.noutputs != 1:
            raise AnalysisError(
                f"open loop must be SISO; got a transfer function with {sys.ninputs} inputs and"
                f" {sys.noutputs} outputs (break one loop first)"
            )
        for arr in (*sys.num_array.ravel(), *sys.den_array.ravel()):
            if not np.all(np.isfinite(np.asarray(arr, dtype=float))):
                raise AnalysisError("open loop transfer function has NaN or infinite coefficients")
    if isinstance(sys, control.StateSpace):
        for name in "ABCD":
            if not np.all(np.isfinite(np.asarray(getattr(sys, name), dtype=float))):
                raise AnalysisError(f"open loop matrix {name} contains NaN or infinite entries")
    try:
        out = LinearSystem.from_control(sys)
    except ModelError:
        raise
    except Exception as exc:  # noqa: BLE001  (python-control's own conversion errors)
        raise AnalysisError(f"cannot convert the python-control loop: {exc}") from exc
    if dt is not None and out.dt != dt:
        raise AnalysisError(f"dt={dt} given for a python-control system whose dt is {out.dt}")
    return out
