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


def new_figure(*, figsize: tuple[float, float] = (7.0, 5.0)):
    """A fresh Figure (Agg canvas), independent of pyplot."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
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
