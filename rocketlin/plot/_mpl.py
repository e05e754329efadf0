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
