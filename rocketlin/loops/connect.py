"""Assemble blocks by signal name into one state space: :func:`connect` and :func:`closed_loop`.

Rules (the engine is described in :mod:`rocketlin.loops._assemble`):

- every block output feeds every block input of the same name; output names must be unique;
- ``connections`` overrides that for the inputs it names:
  ``{'cmd.pitch': 'ctrl.out'}`` or, for sums with gains, ``{'u': {'a': 1.0, 'b': -0.5}}``;
  sources are block outputs or external inputs;
- a block whose input and output share a name is *inserted* on that wire (sensor dynamics,
  filters, Padé delays placed on an existing signal); the raw wire before the k-th insertion is
  ``name[k]``;
- every block input must be driven, listed in ``inputs`` (external) or in ``zero_inputs``;
  anything else raises :class:`~rocketlin.errors.AssemblyError` naming the signal;
- frequency elements (:class:`~rocketlin.blocks.ExactDelay`, ``ZeroOrderHold``) have no state
  space: give ``pade_order`` to replace them by Padé models, or use
  :func:`rocketlin.loops.break_loop`, which applies them exactly.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..blocks.delays import FrequencyElement
from ..errors import AssemblyError
from ..linsys import LinearSystem
from ._assemble import Connections, Item, assemble

__all__ = ["connect", "closed_loop"]


def connect(
    *systems: Item,
    connections: Connections | None = None,
    inputs: Sequence[str] = (),
    outputs: Sequence[str] | None = None,
    zero_inputs: Sequence[str] = (),
    pade_order: int | None = None,
    name: str = "",
) -> LinearSystem:
    """Interconnect ``systems`` by signal name into one :class:`LinearSystem`.

    Parameters
    ----------
    *systems : LinearSystem or FrequencyElement
        The blocks; all with the same sample time.
    connections : mapping, optional
        Explicit sources of inputs: ``{input: output}`` or ``{input: {source: gain, ...}}``.
    inputs : sequence of str
        External inputs of the result (unconnected block inputs, or sources used in
        ``connections``).
    outputs : sequence of str or None
        Outputs of the result (block output names); None for all block outputs.
    zero_inputs : sequence of str
        Block inputs deliberately left at zero (e.g. an unused wind input).
    pade_order : int or None
        Order of the Padé models that replace frequency elements.
    name : str
        Name of the result.

    Returns
    -------
    LinearSystem
        States of all blocks in order (names made unique with the block name on collision),
        inputs ``inputs``, outputs ``outputs``.

    Raises
    ------
    AssemblyError
        Unknown, duplicate or unconnected signals, a frequency element without ``pade_order``,
        or a singular algebraic loop.
    """
    return closed_loop(
        systems,
        connections=connections,
        inputs=inputs,
        outputs=outputs,
        zero_inputs=zero_inputs,
        pade_order=pade_order,
        name=name,
    )


def closed_loop(
    systems: Sequence[Item],
    *,
    connections: Connections | None = None,
    inputs: Sequence[str] = (),
    outputs: Sequence[str] | None = None,
    zero_inputs: Sequence[str] = (),
    pade_order: int | None = None,
    name: str = "closed loop",
) -> LinearSystem:
    """The closed-loop system of ``systems`` (the sequence form of :func:`connect`).

    Its poles are the closed-loop eigenvalues; delays enter through their Padé models of
    ``pade_order``. Parameters as in :func:`connect`.

    Parameters
    ----------
    systems : sequence of LinearSystem or FrequencyElement
        The blocks, wired by signal name; all with the same sample time.
    connections : mapping, optional
        Explicit sources of inputs: ``{input: output}`` or ``{input: {source: gain, ...}}``.
    inputs : sequence of str
        External inputs of the result (unconnected block inputs, or sources used in
        ``connections``).
    outputs : sequence of str or None
        Outputs of the result (block output names); None for all block outputs.
    zero_inputs : sequence of str
        Block inputs deliberately left at zero (e.g. an unused wind input).
    pade_order : int or None
        Order of the Padé models that replace frequency elements (delays).
    name : str
        Name of the result.

    Returns
    -------
    LinearSystem
        The closed loop.
    """
    items = []
    for it in systems:
        if isinstance(it, FrequencyElement):
            if pade_order is None:
                raise AssemblyError(
                    f"{type(it).__name__} {it.name or it.output!r} on {it.input!r} → {it.output!r}"
                    " has no state space: give pade_order, or use break_loop() for the exact"
                    " frequency response"
                )
            it = it.pade(pade_order)
        items.append(it)
    asm = assemble(
        items,
        connections=connections,
        inputs=inputs,
        outputs=outputs,
        zero_inputs=zero_inputs,
        name=name,
    )
    return asm.system
