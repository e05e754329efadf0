"""Eigendecomposition of a block-triangular (reducible) A in O(n²) instead of O(n³).

An open loop broken at the actuator command is often reducible: the actuator drives the plant,
the plant drives sensors and filters, and each bending mode (a 2×2 block) is driven by the gimbal
force without feeding back into the other modes. The strongly connected components of the graph
of A (state j → state i when A[i, j] ≠ 0), in topological order, permute A to block lower
triangular form with diagonal blocks A_kk. For an eigenvalue λ of block k with right/left block
eigenvectors u, w (w u = 1):

* the right eigenvector is zero on blocks upstream of k, u on block k, and downstream
  v_j = (λI − A_jj)⁻¹ Σ_l A_jl v_l (block forward substitution);
* the left eigenvector is zero downstream, w on block k, and upstream
  w_j = (Σ_l w_l A_lj)(λI − A_jj)⁻¹ (block backward substitution);

so W = V⁻¹ exactly and κ₁(V) = ‖V‖₁‖W‖₁ is computed, not estimated. The couplings A_jl are
sparse, so each substitution costs O(n) per eigenvalue. Coinciding eigenvalues of different
blocks make (λI − A_jj) singular; κ then blows up and the caller falls back to a dense
eigendecomposition.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

_MAX_BLOCK_FRACTION = 0.6  # use the block path only when no block holds more of the states


def block_order(A: np.ndarray) -> list[list[np.ndarray]] | None:
    """Diagonal blocks (state index sets) grouped by level, or None when not worth it.

    Level 0 holds blocks driven by no other block; a block's level is one more than the highest
    level of the blocks driving it, so blocks of one level never drive each other.
    """
    n = A.shape[0]
    if n < 8:
        return None
    ncomp, labels = connected_components(csr_matrix(A != 0), directed=True, connection="strong")
    if ncomp < 2 or np.bincount(labels).max() > _MAX_BLOCK_FRACTION * n:
        return None
    rows, cols = np.nonzero(A)
    src, dst = labels[cols], labels[rows]
    keep = src != dst
    edges = np.unique(np.stack([src[keep], dst[keep]], axis=1), axis=0)
    indeg = np.bincount(edges[:, 1], minlength=ncomp) if edges.size else np.zeros(ncomp, int)
    succ: list[list[int]] = [[] for _ in range(ncomp)]
    for a, b in edges:
        succ[a].append(b)
    level = np.zeros(ncomp, dtype=int)
    ready = [k for k in range(ncomp) if indeg[k] == 0]
    while ready:
        k = ready.pop()
        for t in succ[k]:
            level[t] = max(level[t], level[k] + 1)
            indeg[t] -= 1
            if indeg[t] == 0:
                ready.append(t)
    members = [np.flatnonzero(labels == k) for k in range(ncomp)]
    return [[members[k] for k in np.flatnonzero(level == lv)] for lv in range(level.max() + 1)]


def _groups(levels):
    """(level, states (g, s), ...) groups of equal-size blocks within each level."""
    out = []
    for lv, blocks in enumerate(levels):
        sizes = np.array([b.size for b in blocks])
        for s in np.unique(sizes):
            out.append((lv, np.stack([b for b in blocks if b.size == s])))
    return out


def block_eig(A: np.ndarray, levels: list[list[np.ndarray]]):
    """(λ, V, W) with A V = V diag(λ), W = V⁻¹, built level by level (module docstring)."""
    n = A.shape[0]
    lam = np.empty(n, dtype=complex)
    V = np.zeros((n, n), dtype=complex)
    W = np.zeros((n, n), dtype=complex)
    groups = []
    start = 0
    level_states = [np.concatenate(b) for b in levels]
    level_cols: list[list[np.ndarray]] = [[] for _ in levels]
    for lv, idx in _groups(levels):
        g, s = idx.shape
        blocks = A[idx[:, :, None], idx[:, None, :]]  # (g, s, s)
        mu, U = np.linalg.eig(blocks)
        mu, U = mu.astype(complex), U.astype(complex)
        Ui = np.linalg.inv(U)
        cols = np.arange(start, start + g * s).reshape(g, s)
        start += g * s
        lam[cols] = mu
        V[idx[:, :, None], cols[:, None, :]] = U
        W[cols[:, :, None], idx[:, None, :]] = Ui
        groups.append((lv, idx, cols, mu, U, Ui))
        level_cols[lv].append(cols.ravel())
    cols_of = [np.concatenate(c) for c in level_cols]
    for lv, idx, _, mu, U, Ui in groups:  # right eigenvectors, upstream levels first
        if lv == 0:
            continue
        up_states = np.concatenate(level_states[:lv])
        up_cols = np.concatenate(cols_of[:lv])
        rows = idx.ravel()
        coupling = A[np.ix_(rows, up_states)]
        nz = np.flatnonzero(np.any(coupling != 0, axis=0))
        if nz.size == 0:
            continue
        rhs = (coupling[:, nz] @ V[np.ix_(up_states[nz], up_cols)]).reshape(*idx.shape, -1)
        z = np.einsum("gij,gjm->gim", Ui, rhs) / (lam[up_cols][None, None, :] - mu[:, :, None])
        V[np.ix_(rows, up_cols)] = np.einsum("gij,gjm->gim", U, z).reshape(rows.size, -1)
    top = len(levels) - 1
    for lv, idx, _, mu, U, Ui in sorted(groups, key=lambda t: -t[0]):  # left, downstream first
        if lv == top:
            continue
        down_states = np.concatenate(level_states[lv + 1 :])
        down_rows = np.concatenate(cols_of[lv + 1 :])
        states = idx.ravel()
        coupling = A[np.ix_(down_states, states)]
        nz = np.flatnonzero(np.any(coupling != 0, axis=1))
        if nz.size == 0:
            continue
        lhs = (W[np.ix_(down_rows, down_states[nz])] @ coupling[nz, :]).reshape(down_rows.size,
                                                                                *idx.shape)  # fmt: skip
        z = np.einsum("mgj,gji->mgi", lhs, U) / (lam[down_rows][:, None, None] - mu[None, :, :])
        W[np.ix_(down_rows, states)] = np.einsum("mgj,gji->mgi", z, Ui).reshape(down_rows.size, -1)
    return lam, V, W
