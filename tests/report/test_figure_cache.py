"""The cross-run figure cache: a hit is the very image drawn before, and any change of the data,
the resolution or the code is a miss (the figure is drawn again); a broken cache is harmless."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.report.cache import FigureCache, default_cache_folder, job_digest
from rocketlin.report.render import FigureJob, figure_png, render_figures

CALLS: list = []


def line_figure(x, y, title):
    """A small chart; records each call so the tests see what was drawn."""
    from rocketlin.plot._mpl import new_figure

    CALLS.append(title)
    fig = new_figure(figsize=(3, 2), layout=None)
    ax = fig.add_subplot()
    ax.plot(x, y)
    ax.set_title(title)
    return fig


def _jobs(y, title="a"):
    return [FigureJob("one", line_figure, (np.linspace(0, 1, 50), y, title))]


@pytest.fixture
def cache(tmp_path):
    CALLS.clear()
    return FigureCache(tmp_path / "cache")


def test_a_hit_is_the_image_drawn_before_and_draws_nothing(cache):
    y = np.sin(np.linspace(0, 3, 50))
    first = render_figures(_jobs(y), dpi=50, workers=1, cache=cache)
    assert CALLS == ["a"] and cache.misses == 1
    second = render_figures(_jobs(y.copy()), dpi=50, workers=1, cache=cache)
    assert CALLS == ["a"] and cache.hits == 1  # not drawn again
    assert second["one"] == first["one"]
    # and it is the image a fresh drawing gives
    assert first["one"] == figure_png(line_figure(np.linspace(0, 1, 50), y, "a"), 50)


def test_any_change_of_data_resolution_or_text_is_a_miss(cache):
    y = np.sin(np.linspace(0, 3, 50))
    render_figures(_jobs(y), dpi=50, workers=1, cache=cache)
    y2 = y.copy()
    y2[17] = np.nextafter(y2[17], 2.0)  # one sample, one ulp
    render_figures(_jobs(y2), dpi=50, workers=1, cache=cache)
    render_figures(_jobs(y), dpi=60, workers=1, cache=cache)
    render_figures(_jobs(y, title="b"), dpi=50, workers=1, cache=cache)
    assert CALLS == ["a", "a", "a", "b"] and cache.hits == 0


def test_the_key_covers_builder_arguments_dpi_and_code():
    args = (np.arange(3.0), "x")
    k = job_digest(line_figure, args, 100, b"code")
    assert k == job_digest(line_figure, (np.arange(3.0), "x"), 100, b"code")
    assert k != job_digest(line_figure, (np.arange(3.0) + 1e-12, "x"), 100, b"code")
    assert k != job_digest(line_figure, args, 100, b"other code")
    assert k != job_digest(figure_png, args, 100, b"code")
    assert k != job_digest(line_figure, args, 101, b"code")
    assert job_digest(line_figure, (lambda: 0,), 100, b"code") is None  # does not pickle


def test_a_damaged_or_unwritable_cache_only_costs_a_drawing(cache, tmp_path):
    y = np.cos(np.linspace(0, 3, 50))
    good = render_figures(_jobs(y), dpi=50, workers=1, cache=cache)["one"]
    (path,) = cache.folder.glob("*/*.png")
    path.write_bytes(good[: len(good) // 2])  # truncated
    again = render_figures(_jobs(y), dpi=50, workers=1, cache=cache)["one"]
    assert again == good and CALLS == ["a", "a"]
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    out = render_figures(_jobs(y), dpi=50, workers=1, cache=FigureCache(blocked / "c"))
    assert out["one"] == good


def test_unpicklable_arguments_are_drawn_every_time(cache):
    job = FigureJob("f", lambda f: line_figure(np.arange(3.0), np.arange(3.0), f()), (lambda: "u",))
    render_figures([job], dpi=40, workers=1, cache=cache)
    render_figures([job], dpi=40, workers=1, cache=cache)
    assert CALLS == ["u", "u"] and not list(cache.folder.glob("*/*.png"))


def test_prune_keeps_the_folder_within_its_bound(tmp_path):
    c = FigureCache(tmp_path / "c", max_bytes=3000)
    png = figure_png(line_figure(np.arange(3.0), np.arange(3.0), "p"), 40)
    for i in range(6):
        c.put(f"{i:064x}", png)
    c.prune()
    files = list(c.folder.glob("*/*.png"))
    assert sum(f.stat().st_size for f in files) <= 3000 and files


def test_default_folder_honours_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("ROCKETLIN_CACHE_DIR", str(tmp_path / "x"))
    assert default_cache_folder() == tmp_path / "x"
    monkeypatch.setenv("ROCKETLIN_CACHE_DIR", "off")
    assert default_cache_folder() is None
    monkeypatch.delenv("ROCKETLIN_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_folder() == tmp_path / "xdg" / "rocketlin" / "figures"


def test_a_warm_report_embeds_the_same_charts(tmp_path):
    from rocketlin import load_vehicle, vehicle_margins
    from rocketlin.report import write_report

    from .conftest import ROOT

    vehicle = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    results = vehicle_margins(vehicle, slices=["max-q"], axes=["pitch"])
    cache = FigureCache(tmp_path / "cache")
    write_report(vehicle, results, tmp_path / "a", formats=["html"], cache=cache, workers=1)
    drawn = cache.misses
    write_report(vehicle, results, tmp_path / "b", formats=["html"], cache=cache, workers=1)
    assert drawn >= 5 and cache.hits == drawn  # every chart of the second run from the cache
    for page in ("index.html", "slice_01_max-q.html"):
        assert (tmp_path / "a" / page).read_bytes() == (tmp_path / "b" / page).read_bytes()
