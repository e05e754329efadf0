"""Fold a plant input that is the time derivative of another input into it (exact).

A prescribed-motion plant takes the engine motion as three inputs, δ, δ̇ and δ̈
(:mod:`rocketlin.plant.builder`). An actuator that cannot supply δ̈ as a proper signal (first
order: δ̈ = ω_a(u̇ − δ̇)) or δ̇ (ideal: δ̇ = u̇) still drives that plant exactly through the change
of state below, as long as no output that is kept has direct feedthrough from the folded input.

With ``ẋ = A x + b₁ v + b₂ v̇ + B₀ u₀``, ``y = C x + d₁ v + d₂ v̇ + D₀ u₀`` and the new state
``x' = x − b₂ v``:

    ẋ' = A x' + (b₁ + A b₂) v + B₀ u₀,     y = C x' + (d₁ + C b₂) v + d₂ v̇ + D₀ u₀

so the derivative input disappears where ``d₂ = 0``: the transfer from (v, u₀) to y is unchanged
for every signal v (the identity holds for v(s) and v̇(s) = s·v(s)). In the mechanical reading
``x'`` holds the momentum-like velocity ``q̇ + M⁻¹M_fp δ̇`` instead of ``q̇``. Outputs with
``d₂ ≠ 0`` (accelerometers, whose reading contains the engine's inertial reaction
``C_a M⁻¹ M_fp δ̈``) cannot be expressed without v̇: they are removed and listed.
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from ..linsys import LinearSystem

__all__ = ["fold_derivative_inputs"]


def fold_derivative_inputs(
    system: LinearSystem, pairs: list[tuple[str, str]] | tuple[tuple[str, str], ...]
) -> tuple[LinearSystem, tuple[str, ...]]:
    """Remove inputs that are derivatives of other inputs, exactly (module docstring).

    Parameters
    ----------
    system : LinearSystem
        Continuous-time system (a plant's state space).
    pairs : sequence of (derivative, base)
        Input names, e.g. ``('tvc.pitch.delta_ddot', 'tvc.pitch.delta_dot')``; folded in order,
        so ``[(δ̈, δ̇), (δ̇, δ)]`` leaves δ alone.

    Returns
    -------
    (LinearSystem, tuple of str)
        The system without the derivative inputs (states keep their names), and the outputs
        removed because they fed through from a folded input.
    """
    if system.dt is not None:
        raise ModelError("fold_derivative_inputs: continuous-time systems only")
    a, b, c, d = (np.array(m, dtype=float) for m in (system.A, system.B, system.C, system.D))
    inputs, outputs = list(system.inputs), list(system.outputs)
    removed: list[str] = []
    for deriv, base in pairs:
        for name in (deriv, base):
            if name not in inputs:
                raise ModelError(
                    f"fold_derivative_inputs: {system.name!r} has no input {name!r}; inputs {inputs}"
                )
        k, j = inputs.index(deriv), inputs.index(base)
        b2, d2 = b[:, k].copy(), d[:, k].copy()
        scale = max(float(np.abs(d).max(initial=0.0)), 1.0)
        through = np.abs(d2) > 1e-12 * scale
        if np.any(through):
            removed += [outputs[i] for i in np.flatnonzero(through)]
            keep = ~through
            c, d = c[keep], d[keep]
            outputs = [o for o, kp in zip(outputs, keep, strict=True) if kp]
        b[:, j] += a @ b2
        d[:, j] += c @ b2
        b = np.delete(b, k, axis=1)
        d = np.delete(d, k, axis=1)
        del inputs[k]
    out = LinearSystem(
        a, b, c, d, system.states, tuple(inputs), tuple(outputs), dt=system.dt, name=system.name
    )
    return out, tuple(removed)
