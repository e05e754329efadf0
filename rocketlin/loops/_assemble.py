"""The interconnection engine behind connect / break_loop / closed_loop (private).

Blocks are stacked block-diagonally: ``ẋ = A x + B u_b``, ``y_b = C x + D u_b`` with every
block input a *slot* of u_b and every block output a row of y_b. Exogenous signals ξ are the
external inputs, the injections at broken points and the outputs of frequency elements (which are
cut out of the rational part). Each slot is a sum of gains times sources:
``u_b = M y_b + N ξ``; read-outs (requested outputs, broken points, element inputs) likewise
``r = M_r y_b + N_r ξ``. Eliminating y_b:

    (I − D M) y_b = C x + D N ξ          (solved once; singular ⇒ algebraic loop)
    ẋ = (A + B M F C) x + B (M F D N + N) ξ,   r = M_r F C x + (M_r F D N + N_r) ξ

with F = (I − D M)⁻¹. A structural graph (nodes ξ, u_b, x, y_b, r; an edge wherever a matrix
entry is non-zero) is kept for reachability questions (where does a delay sit in the loop?).

**Insertion.** A block whose input and output carry the same name s is inserted on the wire s:
the producer of s feeds the first such block, each feeds the next, and the last one drives every
other consumer of s. Internally the wire before the k-th insertion is named ``s[k]`` (``s[0]``
is the producer's raw output), and those names can be requested or broken too.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.csgraph

from ..blocks.delays import FrequencyElement
from ..errors import AssemblyError
from ..linsys import LinearSystem

Item = LinearSystem | FrequencyElement
Connections = Mapping[str, str | Mapping[str, float]]

_COND_LIMIT = 1e12


@dataclass(frozen=True)
class Assembly:
    """Result of :func:`assemble`.

    ``system`` maps ξ = [external inputs, break injections, element outputs] to
    r = [requested outputs, break read-outs, element inputs] (counts in ``n_*``). ``graph`` is the
    structural adjacency (csr, boolean, from-row to-column); ``xi_nodes`` and ``r_nodes`` give the
    graph node of each ξ and r entry.
    """

    system: LinearSystem
    n_inputs: int
    n_breaks: int
    n_outputs: int
    elements: tuple[FrequencyElement, ...]
    graph: scipy.sparse.csr_matrix
    xi_nodes: np.ndarray
    r_nodes: np.ndarray


@dataclass(frozen=True)
class _Elem:
    element: FrequencyElement
    input: str
    output: str
    label: str


def _item_label(item: Item, k: int) -> str:
    return item.name or f"{type(item).__name__}#{k}"


def _rename_insertions(
    items: Sequence[Item],
) -> tuple[list[LinearSystem | _Elem], dict[str, str]]:
    """Apply the insertion rule; returns renamed items and a map for producer-less wires."""
    passthrough: dict[str, list[int]] = {}
    for k, it in enumerate(items):
        names = (
            sorted(set(it.inputs) & set(it.outputs))
            if isinstance(it, LinearSystem)
            else ([it.input] if it.input == it.output else [])
        )
        for s in names:
            passthrough.setdefault(s, []).append(k)
    in_maps: list[dict[str, str]] = [{} for _ in items]
    out_maps: list[dict[str, str]] = [{} for _ in items]
    upstream: dict[str, str] = {}
    for s, ks in passthrough.items():
        producers = [
            k
            for k, it in enumerate(items)
            if k not in ks and (s in it.outputs if isinstance(it, LinearSystem) else it.output == s)
        ]
        if len(producers) > 1:
            labels = [_item_label(items[k], k) for k in producers]
            raise AssemblyError(f"signal {s!r} is an output of several blocks: {labels}")
        for k in producers:
            out_maps[k][s] = f"{s}[0]"
        if not producers:
            upstream[s] = f"{s}[0]"
        for j, k in enumerate(ks):
            in_maps[k][s] = f"{s}[{j}]"
            out_maps[k][s] = s if j == len(ks) - 1 else f"{s}[{j + 1}]"
    renamed: list[LinearSystem | _Elem] = []
    for k, it in enumerate(items):
        im, om = in_maps[k], out_maps[k]
        if isinstance(it, LinearSystem):
            if im or om:
                it = it.renamed(
                    inputs=[im.get(s, s) for s in it.inputs],
                    outputs=[om.get(s, s) for s in it.outputs],
                )
            renamed.append(it)
        else:
            renamed.append(
                _Elem(
                    it, im.get(it.input, it.input), om.get(it.output, it.output), _item_label(it, k)
                )
            )
    return renamed, upstream


def _check_items(items: Sequence[Item]) -> None:
    if not items:
        raise AssemblyError("nothing to assemble: give at least one system")
    dts = set()
    for k, it in enumerate(items):
        if isinstance(it, LinearSystem):
            dts.add(it.dt)
        elif not isinstance(it, FrequencyElement):
            raise AssemblyError(
                f"item {k} is a {type(it).__name__}; expected a rocketlin LinearSystem or a"
                " frequency element (ExactDelay, ZeroOrderHold)"
            )
    if len(dts) > 1:
        raise AssemblyError(
            f"cannot connect systems with different sample times {sorted(dts, key=str)}"
        )


def _parse_sources(target: str, spec: str | Mapping[str, float]) -> list[tuple[float, str]]:
    if isinstance(spec, str):
        return [(1.0, spec)]
    if isinstance(spec, Mapping):
        return [(float(g), str(src)) for src, g in spec.items()]
    raise AssemblyError(
        f"connection for input {target!r} must be an output name or a mapping"
        f" {{output name: gain}}; got {spec!r}"
    )


def assemble(
    items: Sequence[Item],
    *,
    connections: Connections | None = None,
    inputs: Sequence[str] = (),
    outputs: Sequence[str] | None = None,
    zero_inputs: Sequence[str] = (),
    breaks: Sequence[str] = (),
    name: str = "",
) -> Assembly:
    """Interconnect ``items`` by signal name (see the module docstring)."""
    _check_items(items)
    renamed, upstream = _rename_insertions(items)
    systems = [it for it in renamed if isinstance(it, LinearSystem)]
    elems = [it for it in renamed if isinstance(it, _Elem)]
    connections = dict(connections or {})
    inputs = [upstream.get(s, s) for s in inputs]
    zero_inputs = [upstream.get(s, s) for s in zero_inputs]
    breaks = list(breaks)

    # ---------------------------------------------------------------- outputs (y_b rows)
    produced: dict[str, tuple[str, int]] = {}  # name -> ("y", row) | ("w", element)
    producer_label: dict[str, str] = {}
    row = 0
    for sys in systems:
        for o in sys.outputs:
            _add_producer(produced, producer_label, o, ("y", row), sys.name or "system")
            row += 1
    n_y = row
    for k, e in enumerate(elems):
        _add_producer(produced, producer_label, e.output, ("w", k), e.label)

    # ---------------------------------------------------------------- slots (block inputs)
    slot_names = [s for sys in systems for s in sys.inputs]
    consumers: dict[str, list[str]] = {}
    for sys in systems:
        for s in sys.inputs:
            consumers.setdefault(s, []).append(sys.name or "system")
    for e in elems:
        consumers.setdefault(e.input, []).append(e.label)
    all_slots = set(consumers)

    for lst, what in (
        (inputs, "external input"),
        (zero_inputs, "zero input"),
        (breaks, "break point"),
    ):
        dup = sorted({s for s in lst if lst.count(s) > 1})
        if dup:
            raise AssemblyError(f"{what}s listed more than once: {dup}")
    for s in breaks:
        if s not in all_slots and s not in produced:
            raise AssemblyError(
                f"cannot break the loop at {s!r}: no block has a signal of that name; block inputs"
                f" are {sorted(all_slots)}"
            )
        if s not in all_slots:
            raise AssemblyError(
                f"cannot break the loop at {s!r}: it is an output of {producer_label[s]!r} that no"
                " block consumes"
            )
        if s not in produced and s not in connections:
            raise AssemblyError(
                f"cannot break the loop at {s!r}: no block drives it (it is an open input of"
                f" {consumers[s]})"
            )
    for s in inputs:
        if s in produced:
            raise AssemblyError(
                f"{s!r} is an output of {producer_label[s]!r}; it cannot also be an external input"
            )
        if s in connections:
            raise AssemblyError(
                f"{s!r} is connected explicitly; it cannot also be an external input"
            )
    for s in zero_inputs:
        if s not in all_slots:
            raise AssemblyError(f"zero input {s!r} is not an input of any block")
        if s in produced or s in connections or s in inputs:
            raise AssemblyError(f"zero input {s!r} is connected; it cannot also be set to zero")
    for s in connections:
        if s not in all_slots:
            raise AssemblyError(f"connection target {s!r} is not an input of any block")

    # ---------------------------------------------------------------- exogenous vector ξ
    xi_names = list(inputs) + [f"break:{s}" for s in breaks] + [f"{e.label}:out" for e in elems]
    xi_index = {s: i for i, s in enumerate(inputs)}
    brk_index = {s: len(inputs) + j for j, s in enumerate(breaks)}
    w_index = {k: len(inputs) + len(breaks) + k for k in range(len(elems))}

    def resolve(src: str, target: str) -> tuple[str, int]:
        if src in produced:
            kind, idx = produced[src]
            return ("y", idx) if kind == "y" else ("xi", w_index[idx])
        if src in xi_index:
            return ("xi", xi_index[src])
        raise AssemblyError(
            f"source {src!r} of input {target!r} is neither a block output nor an external input"
        )

    def driver(s: str) -> list[tuple[float, tuple[str, int]]] | None:
        """Source expression of slot name s ignoring breaks (None: unconnected)."""
        if s in connections:
            return [(g, resolve(src, s)) for g, src in _parse_sources(s, connections[s])]
        if s in produced:
            return [(1.0, resolve(s, s))]
        if s in xi_index:
            return [(1.0, ("xi", xi_index[s]))]
        if s in zero_inputs:
            return []
        return None

    exprs: dict[str, list[tuple[float, tuple[str, int]]]] = {}
    unconnected = []
    for s in consumers:
        ex = [(1.0, ("xi", brk_index[s]))] if s in brk_index else driver(s)
        if ex is None:
            unconnected.append(s)
        else:
            exprs[s] = ex
    if unconnected:
        detail = ", ".join(f"{s!r} (input of {consumers[s]})" for s in unconnected)
        raise AssemblyError(
            f"unconnected inputs: {detail}; connect them, list them as external inputs or as"
            " zero_inputs"
        )
    used = {src for s in connections for _, src in _parse_sources(s, connections[s])}
    for s in inputs:
        if s not in all_slots and s not in used:
            raise AssemblyError(f"external input {s!r} feeds no block input")

    # ---------------------------------------------------------------- read-outs r
    out_names = list(outputs) if outputs is not None else list(produced)
    for s in out_names:
        if s not in produced:
            raise AssemblyError(
                f"requested output {s!r} is not an output of any block; block outputs are"
                f" {list(produced)}"
            )
    r_exprs = (
        [[(1.0, resolve(s, s))] for s in out_names]
        + [driver(s) for s in breaks]
        + [exprs[e.input] for e in elems]
    )
    r_names = list(out_names) + [f"break:{s}" for s in breaks] + [f"{e.label}:in" for e in elems]

    # ---------------------------------------------------------------- stacked blocks
    A = scipy.linalg.block_diag(*[s.A for s in systems]) if systems else np.zeros((0, 0))
    B = _blkdiag([s.B for s in systems])
    C = _blkdiag([s.C for s in systems])
    D = _blkdiag([s.D for s in systems])
    n, n_u, n_xi, n_r = A.shape[0], len(slot_names), len(xi_names), len(r_names)
    M, N = np.zeros((n_u, n_y)), np.zeros((n_u, n_xi))
    for j, s in enumerate(slot_names):
        _fill(M, N, j, exprs[s])
    Mr, Nr = np.zeros((n_r, n_y)), np.zeros((n_r, n_xi))
    for j, ex in enumerate(r_exprs):
        _fill(Mr, Nr, j, ex)

    out_labels = [o for sys in systems for o in sys.outputs]
    K = np.eye(n_y) - D @ M
    if n_y:
        cond = np.linalg.cond(K)
        if not np.isfinite(cond) or cond > _COND_LIMIT:
            loop = _algebraic_loop_signals(D @ M, out_labels)
            raise AssemblyError(
                f"singular algebraic loop through signals {loop}: I − D·M has condition number"
                f" {cond:.3g}; add dynamics or remove a direct feedthrough"
            )
        F = np.linalg.solve(K, np.hstack([C, D @ N]))
        Cy, Dy = F[:, :n], F[:, n:]
    else:
        Cy, Dy = np.zeros((0, n)), np.zeros((0, n_xi))
    A_cl = A + B @ M @ Cy
    B_cl = B @ (M @ Dy + N)
    C_r = Mr @ Cy
    D_r = Mr @ Dy + Nr

    states = _unique_states(systems)
    system = LinearSystem(
        A_cl,
        B_cl,
        C_r,
        D_r,
        states,
        tuple(xi_names),
        tuple(r_names),
        dt=systems[0].dt if systems else None,
        name=name,
    )

    # ---------------------------------------------------------------- structural graph
    off = np.cumsum([0, n_xi, n_u, n, n_y, n_r])
    blocks = [
        (0, 1, N.T),
        (0, 4, Nr.T),  # ξ → u_b, ξ → r   (matrices transposed to from×to)
        (1, 2, B.T),
        (1, 3, D.T),  # u_b → x, u_b → y_b
        (2, 2, A.T),
        (2, 3, C.T),  # x → x, x → y_b
        (3, 1, M.T),
        (3, 4, Mr.T),  # y_b → u_b, y_b → r
    ]
    rows, cols = [], []
    for fr, to, mat in blocks:
        i, j = np.nonzero(mat)
        rows.append(i + off[fr])
        cols.append(j + off[to])
    total = int(off[-1])
    rr, cc = np.concatenate(rows), np.concatenate(cols)
    graph = scipy.sparse.csr_matrix((np.ones(rr.size, dtype=bool), (rr, cc)), shape=(total, total))
    return Assembly(
        system=system,
        n_inputs=len(inputs),
        n_breaks=len(breaks),
        n_outputs=len(out_names),
        elements=tuple(e.element for e in elems),
        graph=graph,
        xi_nodes=np.arange(n_xi) + off[0],
        r_nodes=np.arange(n_r) + off[4],
    )


def _add_producer(produced, labels, name, where, label) -> None:
    if name in produced:
        raise AssemblyError(
            f"signal {name!r} is an output of both {labels[name]!r} and {label!r}; rename one"
        )
    produced[name] = where
    labels[name] = label


def _fill(M: np.ndarray, N: np.ndarray, j: int, expr) -> None:
    for g, (kind, idx) in expr:
        (M if kind == "y" else N)[j, idx] += g


def _blkdiag(mats: list[np.ndarray]) -> np.ndarray:
    if not mats:
        return np.zeros((0, 0))
    rows = sum(m.shape[0] for m in mats)
    cols = sum(m.shape[1] for m in mats)
    out = np.zeros((rows, cols))
    i = j = 0
    for m in mats:
        out[i : i + m.shape[0], j : j + m.shape[1]] = m
        i, j = i + m.shape[0], j + m.shape[1]
    return out


def _unique_states(systems: Sequence[LinearSystem]) -> tuple[str, ...]:
    names = [s for sys in systems for s in sys.states]
    if len(set(names)) == len(names):
        return tuple(names)
    seen: set[str] = set()
    out = []
    for k, sys in enumerate(systems):
        for s in sys.states:
            new = s if names.count(s) == 1 else f"{sys.name or f'system{k}'}.{s}"
            while new in seen:
                new = f"{new}#{k}"
            seen.add(new)
            out.append(new)
    return tuple(out)


def _algebraic_loop_signals(dm: np.ndarray, labels: list[str]) -> list[str]:
    adj = scipy.sparse.csr_matrix(dm.T != 0)  # from y_j to y_i where (DM)[i, j] ≠ 0
    _, comp = scipy.sparse.csgraph.connected_components(adj, directed=True, connection="strong")
    out = []
    for i, lab in enumerate(labels):
        if np.count_nonzero(comp == comp[i]) > 1 or dm[i, i] != 0:
            out.append(lab)
    return out


def reachable(graph: scipy.sparse.csr_matrix, source: int) -> np.ndarray:
    """Boolean mask of the nodes reachable from ``source`` (the source itself excluded)."""
    order = scipy.sparse.csgraph.breadth_first_order(
        graph, source, directed=True, return_predecessors=False
    )
    mask = np.zeros(graph.shape[0], dtype=bool)
    mask[order] = True
    mask[source] = False
    return mask
