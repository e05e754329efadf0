"""Break a loop at named points: the open-loop transfer L with the 1 + L = 0 convention.

Breaking at a signal s (by default each axis's actuator command ``cmd.{axis}``) cuts the wire
between its driver and its consumers: an injection u feeds the consumers, and the driver's value
y is read out. With T the transfer u → y (everything else closed),

    L = −T,   closed loop ⇔ det(I + L) = 0                          (docs/theory/margins.md)

so that a negative-feedback loop K·G (controller output cmd = −K·measurement) gives L = K·G.
Several points at once give the square MIMO L (all those loops open, the others closed);
:func:`loop_at_a_time` breaks each point alone.

**Frequency elements** (exact delays, zero-order holds) stay out of the rational part. With
their ports cut, the assembled system G maps [u, w] → [y, z] (w: element outputs, z: element
inputs), and at each frequency

    T(jω) = G_uy + G_wy Δ (I − G_wz Δ)⁻¹ G_uz,   Δ = diag(element responses),

which :meth:`OpenLoop.response` evaluates exactly. :attr:`OpenLoop.system` is L with every
element replaced by a unit gain; a structural (graph) analysis tells where each element sits:
``'input:s'`` (every path from the injection at s passes through it, and it lies in no other
loop: it multiplies column s of L), ``'output:s'`` (likewise the read-out at s), ``'unused'``
(it does not affect L) or ``'coupled'``. When all elements that matter are pure delays in
series, ``L(jω) = system(jω)·e^(−jωτ)`` with τ = :attr:`OpenLoop.delay`, the exact input delay
the analysis layer takes; otherwise ``delay`` is None and :meth:`OpenLoop.response` (or
:meth:`OpenLoop.with_pade`) is the way to evaluate L.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import scipy.sparse

from .._frozen import value_object
from ..blocks.delays import FrequencyElement
from ..errors import AssemblyError
from ..linsys import LinearSystem
from ._assemble import Assembly, Connections, Item, assemble, reachable

__all__ = ["OpenLoop", "break_loop", "loop_at_a_time", "default_break_points"]


@value_object
@dataclass(frozen=True)
class OpenLoop:
    """The open loop L at one or more break points (1 + L = 0 convention).

    Attributes
    ----------
    at : tuple of str
        Break points, the order of L's rows and columns.
    system : LinearSystem
        L with frequency elements as unit gains; inputs and outputs named ``at``.
    augmented : LinearSystem
        T with element ports cut (not negated): inputs ``in:{s}`` and ``{element}:out``,
        outputs ``out:{s}`` and ``{element}:in``.
    elements : tuple of FrequencyElement
        The frequency elements, in the order of ``augmented``'s element ports.
    placements : tuple of str
        Per element: ``'input:{s}'``, ``'output:{s}'``, ``'unused'`` or ``'coupled'``.
    delay : float or None
        τ, s, with L(jω) = system(jω)·e^(−jωτ) exactly; None when L is not of that form.
    """

    at: tuple[str, ...]
    system: LinearSystem
    augmented: LinearSystem
    elements: tuple[FrequencyElement, ...]
    placements: tuple[str, ...]
    delay: float | None

    @property
    def size(self) -> int:
        """Number of break points (1 for a SISO loop)."""
        return len(self.at)

    def response(self, omega: np.ndarray) -> np.ndarray:
        """Exact L(jω), frequency elements included; omega rad/s (n,), result (n, p, p)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        g = self.augmented.frequency_response(omega)
        p = self.size
        if not self.elements:
            return -g
        delta = np.stack([e.response(omega) for e in self.elements], axis=-1)  # (n, ne)
        g11, g12 = g[:, :p, :p], g[:, :p, p:]
        g21, g22 = g[:, p:, :p], g[:, p:, p:]
        ne = delta.shape[1]
        lhs = np.eye(ne)[None] - g22 * delta[:, None, :]
        t = g11 + (g12 * delta[:, None, :]) @ np.linalg.solve(lhs, g21)
        return -t

    def with_pade(self, order: int) -> LinearSystem:
        """L as a state space with every frequency element replaced by its Padé model."""
        if not self.elements:
            return self.system
        return _close(self.augmented, self.at, [e.pade(order) for e in self.elements])


def default_break_points(systems: Sequence[Item]) -> tuple[str, ...]:
    """The axis commands ``cmd.{axis}`` that some block drives and another consumes, in order.

    When there are none (no axis-level commands, e.g. engines commanded directly), every
    ``cmd.*`` loop signal is used. With engine mixing the engine commands
    ``cmd.{engine}.{plane}`` are therefore not broken by default.

    Parameters
    ----------
    systems : sequence of LinearSystem or FrequencyElement
        The blocks, wired by signal name; all with the same sample time.

    Returns
    -------
    tuple of str
        The loop signals to break.
    """
    produced, consumed = set(), []
    for it in systems:
        if isinstance(it, LinearSystem):
            produced.update(it.outputs)
            consumed += list(it.inputs)
        elif isinstance(it, FrequencyElement):
            produced.add(it.output)
            consumed.append(it.input)
    loop = [s for s in dict.fromkeys(consumed) if s.startswith("cmd.") and s in produced]
    axes = [s for s in loop if "." not in s[len("cmd.") :]]
    return tuple(axes or loop)


def break_loop(
    systems: Sequence[Item],
    at: str | Sequence[str] | None = None,
    *,
    connections: Connections | None = None,
    zero_inputs: Sequence[str] = (),
    name: str = "L",
) -> OpenLoop:
    """Break the loop at ``at`` (all points at once) and return the open loop L.

    Parameters
    ----------
    systems : sequence of LinearSystem or FrequencyElement
        The blocks of the loop (plant, actuators, sensors, filters, control laws, delays).
    at : str or sequence of str or None
        Break point(s): signal names that a block drives and another consumes (or inputs fed by
        ``connections``). None: every axis command ``cmd.{axis}``
        (:func:`default_break_points`).
    connections : mapping, optional
        Explicit input sources, as in :func:`rocketlin.loops.connect`.
    zero_inputs : sequence of str
        Block inputs left at zero (disturbance inputs such as ``wind.pitch.alpha``); every other
        block input must be connected.
    name : str
        Name of :attr:`OpenLoop.system`.

    Raises
    ------
    AssemblyError
        A break point that does not exist or is not a loop signal, unconnected inputs, singular
        algebraic loops.
    """
    points = _points(systems, at)
    asm = assemble(
        systems,
        connections=connections,
        zero_inputs=zero_inputs,
        outputs=(),
        breaks=points,
        name=name,
    )
    ne = len(asm.elements)
    aug = asm.system.renamed(
        inputs=[f"in:{s}" for s in points] + [f"element{k}:out" for k in range(ne)],
        outputs=[f"out:{s}" for s in points] + [f"element{k}:in" for k in range(ne)],
        name=name,
    )
    units = [_unit(f"element{k}", aug.dt) for k in range(ne)]
    system = _close(aug, points, units) if ne else _negate(aug, points, name)
    placements = _placements(asm, points)
    delay = _series_delay(asm, points, placements)
    return OpenLoop(
        at=points,
        system=system,
        augmented=aug,
        elements=asm.elements,
        placements=placements,
        delay=delay,
    )


def loop_at_a_time(
    systems: Sequence[Item],
    at: Sequence[str] | None = None,
    *,
    connections: Connections | None = None,
    zero_inputs: Sequence[str] = (),
) -> Mapping[str, OpenLoop]:
    """Break each point of ``at`` alone (the others closed); a read-only {point: OpenLoop}.

    Parameters
    ----------
    systems : sequence of LinearSystem or FrequencyElement
        The blocks, wired by signal name; all with the same sample time.
    at : sequence of str or None
        Signals to break, one at a time; None: :func:`default_break_points`.
    connections : mapping, optional
        Explicit sources of inputs: ``{input: output}`` or ``{input: {source: gain, ...}}``.
    zero_inputs : sequence of str
        Block inputs deliberately left at zero (e.g. an unused wind input).

    Returns
    -------
    Mapping[str, OpenLoop]
        The open loop at each point (1 + L = 0 convention).
    """
    points = _points(systems, at)
    return MappingProxyType(
        {
            s: break_loop(
                systems, s, connections=connections, zero_inputs=zero_inputs, name=f"L[{s}]"
            )
            for s in points
        }
    )


# ------------------------------------------------------------------------------- helpers
def _points(systems: Sequence[Item], at: str | Sequence[str] | None) -> tuple[str, ...]:
    if at is None:
        points = default_break_points(systems)
        if not points:
            raise AssemblyError(
                "no default break point: no 'cmd.*' signal is both driven and consumed; name one"
                " with at="
            )
        return points
    points = (at,) if isinstance(at, str) else tuple(at)
    if not points:
        raise AssemblyError("at must name at least one break point")
    return points


def _unit(label: str, dt: float | None = None) -> LinearSystem:
    return LinearSystem(
        np.zeros((0, 0)),
        np.zeros((0, 1)),
        np.zeros((1, 0)),
        np.ones((1, 1)),
        (),
        (f"{label}:in",),
        (f"{label}:out",),
        dt=dt,
        name=label,
    )


def _negate(t: LinearSystem, points: tuple[str, ...], name: str) -> LinearSystem:
    p = len(points)
    return LinearSystem(
        t.A, t.B[:, :p], -t.C[:p], -t.D[:p, :p], t.states, points, points, dt=t.dt, name=name
    )


def _close(aug: LinearSystem, points: tuple[str, ...], parts: list[LinearSystem]) -> LinearSystem:
    """L from the cut system ``aug`` with each element port pair closed through ``parts[k]``."""
    parts = [
        q.renamed(inputs=[f"element{k}:in"], outputs=[f"element{k}:out"])
        for k, q in enumerate(parts)
    ]
    asm = assemble(
        [aug, *parts],
        connections={f"in:{s}": f"out:{s}" for s in points},
        outputs=(),
        breaks=[f"in:{s}" for s in points],
        name=aug.name,
    )
    return _negate(asm.system, points, aug.name)


def _placements(asm: Assembly, points: tuple[str, ...]) -> tuple[str, ...]:
    p, ne = len(points), len(asm.elements)
    if not ne:
        return ()
    u = asm.xi_nodes[asm.n_inputs : asm.n_inputs + p]
    w = asm.xi_nodes[asm.n_inputs + p :]
    y = asm.r_nodes[asm.n_outputs : asm.n_outputs + p]
    z = asm.r_nodes[asm.n_outputs + p :]
    out = []
    for e in range(ne):
        others = [f for f in range(ne) if f != e]
        g = _with_edges(asm.graph, z[others], w[others])
        from_u = [reachable(g, int(node)) for node in u]
        from_w = reachable(g, int(w[e]))
        feeds = [k for k in range(p) if from_u[k][z[e]]]
        reaches = [i for i in range(p) if from_w[y[i]]]
        if not feeds or not reaches:
            out.append("unused")
        elif from_w[z[e]]:
            out.append("coupled")
        elif len(feeds) == 1 and not np.any(from_u[feeds[0]][y]):
            out.append(f"input:{points[feeds[0]]}")
        elif len(reaches) == 1 and not any(fu[y[reaches[0]]] for fu in from_u):
            out.append(f"output:{points[reaches[0]]}")
        else:
            out.append("coupled")
    return tuple(out)


def _with_edges(graph: scipy.sparse.csr_matrix, src, dst) -> scipy.sparse.csr_matrix:
    if len(src) == 0:
        return graph
    extra = scipy.sparse.csr_matrix(
        (np.ones(len(src), dtype=bool), (np.asarray(src), np.asarray(dst))), shape=graph.shape
    )
    return (graph + extra).tocsr()


def _series_delay(
    asm: Assembly, points: tuple[str, ...], placements: tuple[str, ...]
) -> float | None:
    """τ with L = system·e^(−sτ) when every relevant element is a pure delay in series."""
    p = len(points)
    if not placements:
        return 0.0
    col, row = np.zeros(p), np.zeros(p)
    for e, where in zip(asm.elements, placements, strict=True):
        if where == "unused":
            continue
        if where == "coupled" or e.pure_delay is None:
            return None
        side, s = where.split(":", 1)
        (col if side == "input" else row)[points.index(s)] += e.pure_delay
    # entries of L that are structurally non-zero (all elements closed)
    w = asm.xi_nodes[asm.n_inputs + p :]
    z = asm.r_nodes[asm.n_outputs + p :]
    g = _with_edges(asm.graph, z, w)
    u = asm.xi_nodes[asm.n_inputs : asm.n_inputs + p]
    y = asm.r_nodes[asm.n_outputs : asm.n_outputs + p]
    totals = {
        float(row[i] + col[k])
        for k in range(p)
        for i, hit in enumerate(reachable(g, int(u[k]))[y])
        if hit
    }
    if len(totals) > 1:
        return None
    return totals.pop() if totals else 0.0
