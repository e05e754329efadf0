"""Private matplotlib helpers: figures without pyplot, shared colours.

Figures are created as :class:`matplotlib.figure.Figure` objects (no pyplot, no global figure
registry, no GUI backend); they render with Agg when saved.
"""

from __future__ import annotations

PASS_COLOUR = "#2e7d32"
FAIL_COLOUR = "#c62828"
ZONE_COLOUR = "#e53935"
BENDING_COLOUR = "#6a1b9a"
SLOSH_COLOUR = "#00838f"
AXIS_COLOURS = {"pitch": "#1565c0", "yaw": "#ef6c00", "roll": "#558b2f"}


def new_figure(*, figsize: tuple[float, float] = (7.0, 5.0), layout: str | None = "constrained"):
    """A fresh Figure (Agg canvas), independent of pyplot.

    ``layout=None`` leaves the subplot positions to the caller (``subplots_adjust``): much
    faster to draw than the constrained layout, for batch reports.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def axes_or_new(ax, *, figsize: tuple[float, float] = (7.0, 5.0)):
    """``ax`` itself, or one Axes on a new Figure."""
    if ax is not None:
        return ax
    return new_figure(figsize=figsize).add_subplot()


def colour_cycle(i: int) -> str:
    """The i-th colour of matplotlib's default cycle."""
    from matplotlib import rcParams

    colours = rcParams["axes.prop_cycle"].by_key().get("color", ["C0"])
    return colours[i % len(colours)]


def plain_log_ticks(axis) -> None:
    """Label a log-scaled axis ``axis`` (an XAxis/YAxis) as plain numbers (0.1, 1, 10), no mathtext.

    Faster to draw than the default 10^k labels, and as readable for frequencies.
    """
    from matplotlib.ticker import FuncFormatter, NullFormatter

    axis.set_major_formatter(FuncFormatter(lambda x, _pos: f"{x:g}"))
    axis.set_minor_formatter(NullFormatter())


def light_log_grid(ax, axis: str = "x", *, lw: float = 0.3, alpha: float = 0.6) -> None:
    """Minor grid lines of a log-scaled ``axis`` ('x' or 'y') of ``ax`` without minor ticks.

    The lines at 2…9 × 10ᵏ inside the current limits are drawn as one LineCollection and the
    minor ticks are turned off: the same grid as ``grid(which='both')``, without the dozens of
    matplotlib Tick objects (two lines and two texts each) that made up most of a Bode chart's
    drawing time. Call it after the axis limits are final.
    """
    import numpy as np
    from matplotlib import rcParams
    from matplotlib.collections import LineCollection
    from matplotlib.ticker import NullLocator

    lo, hi = sorted(ax.get_xlim() if axis == "x" else ax.get_ylim())
    if not (lo > 0 and np.isfinite(hi) and hi > lo):
        return
    decades = np.arange(np.floor(np.log10(lo)), np.ceil(np.log10(hi)) + 1)
    v = (np.arange(2.0, 10.0)[None, :] * 10.0 ** decades[:, None]).ravel()
    v = v[(v > lo) & (v < hi)]
    if axis == "x":
        segs = [((x, 0.0), (x, 1.0)) for x in v]
        transform = ax.get_xaxis_transform()
        ax.xaxis.set_minor_locator(NullLocator())
    else:
        segs = [((0.0, y), (1.0, y)) for y in v]
        transform = ax.get_yaxis_transform()
        ax.yaxis.set_minor_locator(NullLocator())
    ax.add_collection(LineCollection(segs, transform=transform, colors=rcParams["grid.color"], linewidths=lw,
                                     alpha=alpha, zorder=0.5), autolim=False)  # fmt: skip
