"""The background figure pool: figures submitted early are drawn while the caller computes, each
once, identical to a serial drawing; a section's figure jobs land at their slots in the HTML and
on PDF pages; the flight section's chart is such a job and can be cached."""

from __future__ import annotations

import os

import numpy as np
import pytest

from rocketlin.report import ReportSection, write_report
from rocketlin.report.cache import FigureCache, job_digest, source_fingerprint
from rocketlin.report.render import FigureJob, FigurePool, figure_png, render_figures


def line_figure(x, y, title, parent=None):
    """A small chart; when ``parent`` is given, fails unless drawn in that process."""
    from rocketlin.plot._mpl import new_figure

    if parent is not None and os.getpid() != parent:
        raise AssertionError("drawn in a worker")
    fig = new_figure(figsize=(3, 2), layout=None)
    ax = fig.add_subplot()
    ax.plot(x, y)
    ax.set_title(title)
    return fig


def _jobs(n, prefix="f"):
    x = np.linspace(0.0, 1.0, 40)
    return [FigureJob(f"{prefix}{i}", line_figure, (x, np.sin((i + 1) * x), f"{prefix}{i}"))
            for i in range(n)]  # fmt: skip


def _serial(jobs, dpi=40):
    return {j.key: figure_png(j.builder(*j.args), dpi) for j in jobs}


def test_the_pool_draws_each_submitted_figure_as_a_serial_drawing_does():
    jobs = _jobs(4)
    with FigurePool(dpi=40, workers=2) as pool:
        pool.submit(jobs)
        pool.submit(jobs[:2])  # keys seen before: not drawn again
        late = _jobs(1, prefix="late")
        pool.submit(late)  # while the first batch's workers run: drawn in this process
        got = pool.result()
    assert got == _serial(jobs + late)
    assert list(got) == [j.key for j in jobs + late]
    assert len({*got.values()}) == len(got)  # distinct charts, none taken for another


def test_a_batch_after_a_running_one_is_drawn_in_this_process():
    x = np.linspace(0.0, 1.0, 10)
    here = [
        FigureJob(f"here{i}", line_figure, (x, x * i, f"here{i}", os.getpid())) for i in range(2)
    ]
    with FigurePool(dpi=40, workers=2) as pool:
        pool.submit(_jobs(2))
        pool.submit(here)  # two jobs, two workers allowed: still no fork beside running workers
        got = pool.result([j.key for j in here])
    assert got == {j.key: figure_png(line_figure(*j.args[:3]), 40) for j in here}


def test_the_pool_reads_and_fills_the_cache(tmp_path):
    jobs = _jobs(3)
    cache = FigureCache(tmp_path / "c")
    first = render_figures(jobs, dpi=40, workers=2, cache=cache)
    assert cache.hits == 0 and len(list(cache.folder.glob("*/*.png"))) == 3
    again = FigureCache(tmp_path / "c")
    with FigurePool(dpi=40, workers=2, cache=again) as pool:
        pool.submit(jobs)
        assert again.hits == 3  # found at submission: nothing is drawn
        assert pool.result() == first


def _section_report(tmp_path, section):
    from rocketlin import load_vehicle, vehicle_margins

    from .conftest import ROOT

    vehicle = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    results = vehicle_margins(vehicle, slices=["max-q"], axes=["pitch"])
    return write_report(vehicle, results, tmp_path / "r", formats=["html", "pdf"], workers=1,
                        extra_sections=[section])  # fmt: skip


def test_a_sections_figure_jobs_are_placed_at_their_slots_and_on_pdf_pages(tmp_path):
    from rocketlin.report.html import png_img

    x = np.linspace(0.0, 1.0, 30)
    jobs = (FigureJob("a", line_figure, (x, x, "a")), FigureJob("b", line_figure, (x, -x, "b")))
    html = f"<p>first</p>{ReportSection.slot(0)}<p>second</p>{ReportSection.slot(1)}"
    files = _section_report(tmp_path, ReportSection(title="Lazy", html=html, jobs=jobs))
    index = (files.folder / "index.html").read_text(encoding="utf-8")
    assert "rocketlin-figure-" not in index
    a, b = (png_img(figure_png(line_figure(*j.args), 100), alt="Lazy") for j in jobs)
    assert f"<p>first</p>{a}<p>second</p>{b}" in index
    without = _section_report(tmp_path / "w", ReportSection(title="Lazy", html="<p>x</p>"))
    assert _pages(files.folder / "report.pdf") - _pages(without.folder / "report.pdf") == 2


def _pages(pdf) -> int:
    import re

    return len(re.findall(rb"/Type\s*/Page[^s]", pdf.read_bytes()))


def test_section_jobs_must_be_figure_jobs():
    from rocketlin.report import ReportError

    with pytest.raises(ReportError, match="FigureJob"):
        ReportSection(title="x", html="", jobs=(object(),))


def test_the_flight_sections_chart_is_a_cacheable_job_of_the_same_image():
    from rocketlin import load_vehicle
    from rocketlin.analysis import flight_margins
    from rocketlin.plot.flight import flight_figure
    from rocketlin.report.flight import flight_section

    from .conftest import ROOT

    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    fm = flight_margins(v, step=20.0, axes=("pitch",))
    lazy = flight_section(fm, criteria=v.criteria, seconds=1.0, draw=False)
    drawn = flight_section(fm, criteria=v.criteria, seconds=1.0)
    (job,) = lazy.jobs
    assert not lazy.figures and not lazy.pngs and ReportSection.slot(0) in lazy.html
    assert job_digest(job.builder, job.args, 100, source_fingerprint()) is not None
    assert figure_png(job.builder(*job.args), 100) == drawn.pngs[0]
    assert figure_png(flight_figure(fm, v.criteria), 100) == drawn.pngs[0]


def test_submitting_without_start_only_looks_up_the_cache(tmp_path):
    jobs = _jobs(3)
    cache = FigureCache(tmp_path / "c")
    render_figures(jobs[:1], dpi=40, workers=1, cache=cache)
    with FigurePool(dpi=40, workers=2, cache=FigureCache(tmp_path / "c")) as pool:
        pool.submit(jobs, start=False)
        assert pool.pending == 2 and not pool._executors  # the hit is not pending, nothing runs
        pool.start()
        assert pool.pending == 0
        assert pool.result() == _serial(jobs)
    with FigurePool(dpi=40, workers=1) as pool:
        pool.submit(jobs, start=False)
        assert pool.result(["f2"]) == {"f2": _serial(jobs)["f2"]}  # result() starts them
