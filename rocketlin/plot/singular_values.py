"""Singular-value plots of a MIMO loop and multi-loop disk margins against flight time.

:func:`singular_value_plot` draws σ(I + L(jω)) or σ(I + L(jω)⁻¹) (all singular values, the
smallest bold) in dB against frequency, from
:class:`~rocketlin.analysis.SingularValueData`; a small σ_min(I + L) means a small simultaneous
perturbation of the loops reaches instability (Lehtomaki, Sandell & Athans, IEEE TAC 1981).
The worst frequency of a :class:`~rocketlin.analysis.MultiloopDiskMargin` can be marked.

:func:`multiloop_history_plot` draws, for every slice of a three-axis analysis, the
simultaneous disk gain margin at the actuator inputs and at the sensor outputs and each axis's
loop-at-a-time disk gain margin, against flight time.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..axes import AXES
from ._mpl import AXIS_COLOURS, axes_or_new, plain_log_ticks

__all__ = ["singular_value_plot", "multiloop_history_plot"]

_WHICH = {
    "i_plus_l": ("sigma_i_plus_l", "σ(I + L)"),
    "i_plus_l_inv": ("sigma_i_plus_l_inv", "σ(I + L⁻¹)"),
}


def singular_value_plot(data, *, which: str = "i_plus_l", disk=None, ax=None, label: str = ""):
    """σ(I + L) or σ(I + L⁻¹) in dB against ω (rad/s, log).

    Parameters
    ----------
    data : SingularValueData
    which : {"i_plus_l", "i_plus_l_inv"}
    disk : MultiloopDiskMargin, optional
        Its worst frequency is marked.
    ax : matplotlib Axes, optional
    label : str
        Prefix of the legend entries.

    Returns
    -------
    dict
        ``{"lines": [...], "min": Line2D, "marker": Line2D or None}`` (``min`` None when every
        value is inf: I + L⁻¹ of a singular L).
    """
    if which not in _WHICH:
        raise ValueError(
            f"singular_value_plot: which must be one of {tuple(_WHICH)}; got {which!r}"
        )
    field, name = _WHICH[which]
    ax = axes_or_new(ax)
    sv = np.asarray(getattr(data, field))
    w = np.asarray(data.omega)
    with np.errstate(divide="ignore"):
        db = 20.0 * np.log10(np.where(np.isfinite(sv), sv, np.nan))
    if not np.any(np.isfinite(db)):
        ax.text(0.5, 0.5, f"{name}: L is singular (more sensors than actuators)",
                ha="center", va="center", transform=ax.transAxes, fontsize=8)  # fmt: skip
        return {"lines": [], "min": None, "marker": None}
    lines = [ax.semilogx(w, db[:, k], color="0.6", lw=0.8)[0] for k in range(db.shape[1] - 1)]
    low = ax.semilogx(w, db[:, -1], color=AXIS_COLOURS["pitch"], lw=1.8,
                      label=f"{label}σ_min {name[1:]}".strip())[0]  # fmt: skip
    if lines:
        lines[0].set_label(f"{label}other σ".strip())
    ax.axhline(0.0, color="0.3", lw=0.6)
    marker = None
    if disk is not None and np.isfinite(disk.frequency):
        j = int(np.argmin(np.abs(w - disk.frequency)))
        marker = ax.plot([w[j]], [db[j, -1]], "v", color="#c62828",
                         label=f"worst case {disk.frequency:.3g} rad/s")[0]  # fmt: skip
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel(f"{name} (dB)")
    plain_log_ticks(ax.xaxis)
    ax.grid(True, which="both", lw=0.3)
    ax.legend(loc="best", fontsize=8)
    return {"lines": lines + [low], "min": low, "marker": marker}


def multiloop_history_plot(results: Sequence, *, ax=None) -> dict:
    """Disk gain margins of a three-axis analysis against flight time.

    Parameters
    ----------
    results : sequence of ThreeAxisMargins
    ax : matplotlib Axes, optional

    Returns
    -------
    dict
        ``{name: Line2D}`` for "input", "output" and each axis.
    """
    ax = axes_or_new(ax)
    t = np.array([r.t for r in results], dtype=float)
    out = {}

    def series(get):
        vals = []
        for r in results:
            try:
                v = get(r)
            except (AttributeError, IndexError, TypeError):
                v = np.nan
            vals.append(np.nan if v is None else float(v))
        return np.array(vals)

    out["input"] = ax.plot(t, series(lambda r: r.input_disk.gain_margin_db), "k-o", ms=5,
                           label="simultaneous, actuator inputs")[0]  # fmt: skip
    out["output"] = ax.plot(t, series(lambda r: r.output_disk.gain_margin_db), "k--s", ms=4,
                            label="simultaneous, sensor outputs")[0]  # fmt: skip
    for k, axis in enumerate(AXES):
        out[axis] = ax.plot(
            t,
            series(lambda r, k=k: r.input_disk.channel_gain_margin_db[k]),
            ":^",
            color=AXIS_COLOURS[axis],
            ms=4,
            label=f"{axis} loop-at-a-time",
        )[0]
    ax.set_xlabel("flight time (s)")
    ax.set_ylabel("disk gain margin (dB)")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    return out
