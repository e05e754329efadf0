"""The extension point of the margin report: extra sections supplied by other tools.

A :class:`ReportSection` is a titled HTML body fragment for ``index.html`` plus the matplotlib
figures that carry the same content in ``report.pdf``; or figures still to draw
(:class:`~rocketlin.report.render.FigureJob`), which the report draws with its own (parallel,
cached) figures and places at their :meth:`ReportSection.slot` markers in the HTML and on pages
of the PDF. :func:`rocketlin.report.write_report`
appends every section it is given (``extra_sections=``) after the built-in content, e.g. the
dispersion analysis's section.
"""

from __future__ import annotations

from dataclasses import dataclass

from .._frozen import value_object
from .errors import ReportError

__all__ = ["ReportSection"]


@value_object
@dataclass(frozen=True)
class ReportSection:
    """An extra section of a margin report.

    Attributes
    ----------
    title : str
        Section heading (plain text; escaped when written).
    html : str
        HTML body fragment (no ``<html>``/``<body>``), self-contained: images as ``data:`` URIs
        or inline SVG, no scripts fetching anything.
    figures : tuple of matplotlib Figure
        Pages for the PDF, in order (may be empty).
    pngs : tuple of bytes
        The figures already rendered as PNG (same order, e.g. those the section's ``html``
        embeds): the PDF uses them instead of drawing the figures again. Empty: drawn.
    jobs : tuple of FigureJob
        Figures the report draws (after ``figures`` in the PDF); the i-th one's image replaces
        the marker :meth:`slot` ``(i)`` in ``html``.
    verdict : tuple of (bool, str), optional
        A verdict that belongs in the report's headline (the index banner and the PDF's title
        page) beside the slices' own: whether it holds, and one line saying what it is (e.g.
        the whole-flight check). A failing one turns the headline red.
    """

    title: str
    html: str
    figures: tuple = ()
    pngs: tuple = ()
    jobs: tuple = ()
    verdict: tuple[bool, str] | None = None

    @staticmethod
    def slot(i: int) -> str:
        """The marker in ``html`` that the image of ``jobs[i]`` replaces."""
        return f"<!--rocketlin-figure-{int(i)}-->"

    def __post_init__(self) -> None:
        if not isinstance(self.title, str) or not isinstance(self.html, str):
            raise ReportError(
                f"ReportSection: title and html must be str; got {type(self.title).__name__}"
                f" and {type(self.html).__name__}"
            )
        object.__setattr__(self, "figures", tuple(self.figures))
        object.__setattr__(self, "pngs", tuple(self.pngs))
        object.__setattr__(self, "jobs", tuple(self.jobs))
        if self.verdict is not None:
            ok, text = self.verdict
            if not isinstance(ok, bool) or not isinstance(text, str):
                raise ReportError(
                    f"ReportSection {self.title!r}: verdict must be (bool, str); got {self.verdict!r}"
                )
        from .render import FigureJob

        if not all(isinstance(j, FigureJob) for j in self.jobs):
            raise ReportError(f"ReportSection {self.title!r}: jobs must be FigureJob objects")
        if self.pngs and len(self.pngs) != len(self.figures):
            raise ReportError(
                f"ReportSection {self.title!r}: {len(self.pngs)} PNG images for"
                f" {len(self.figures)} figures (give one per figure, or none)"
            )
