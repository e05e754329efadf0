"""One path from vehicle to report: the figures show the analysed loop, each loop is built once.

Issue 21: a report used to rebuild every loop for its charts (with the default options and the
unfiltered mode list), so with ``PlantOptions(n_modes=1)`` the charts marked ``bend2.pitch``,
which the analysed loop does not contain.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rocketlin.loops.tvc as tvc_module
from rocketlin.analysis.vehicle import vehicle_margins
from rocketlin.cli import EXIT_OK, main
from rocketlin.loops import LoopOptions
from rocketlin.plant import PlantOptions
from rocketlin.report.views import loop_view

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"


@pytest.fixture
def build_counter(monkeypatch):
    """Count the plant builds and loop breaks inside tvc_loop, per (slice, axis)."""
    counts: dict[tuple[str, str], int] = {}
    real_break = tvc_module.break_loop

    def counting_break(blocks, *, at, **kw):
        axis = at.split(".", 1)[1]
        key = (counting_break.slice_name, axis)
        counts[key] = counts.get(key, 0) + 1
        return real_break(blocks, at=at, **kw)

    real_build = tvc_module.build_plant

    def counting_build(vehicle, time_slice, **kw):
        counting_break.slice_name = time_slice.name
        return real_build(vehicle, time_slice, **kw)

    monkeypatch.setattr(tvc_module, "break_loop", counting_break)
    monkeypatch.setattr(tvc_module, "build_plant", counting_build)
    return counts


def test_report_run_builds_each_loop_once(tmp_path, build_counter, capsys):
    code = main(["report", str(QUICKSTART), "--out", str(tmp_path / "r"), "-q"])
    assert code == EXIT_OK, capsys.readouterr()
    slices = ("liftoff", "max-q", "burnout")
    delivered = {(s, a) for s in slices for a in ("pitch", "yaw")}
    assert delivered <= set(build_counter)
    # every loop — the delivered slices' and the flight-wide grid's — is assembled exactly once
    assert set(build_counter.values()) == {1}, build_counter
    assert (tmp_path / "r" / "index.html").exists() and (tmp_path / "r" / "report.pdf").exists()


def test_figures_use_the_analysed_loop_with_one_mode(quickstart, build_counter):
    options = LoopOptions(plant=PlantOptions(n_modes=1))
    (result,) = vehicle_margins(quickstart, axes=("pitch",), slices=["max-q"], options=options)
    assert result.options is options and result.time_slice.name == "max-q"
    analysed = [m.name for m in result.modes.modes]
    assert "bend1.pitch" in analysed and "bend2.pitch" not in analysed
    assert not any(c.startswith("bend2") for c in result.loop.plant.coordinates)
    view = loop_view(result)
    assert build_counter == {("max-q", "pitch"): 1}  # the view built nothing
    assert [m.name for m in view.response.modes] == analysed
    # the charted response is that loop's: L(jω) at the classified bend1 frequency
    w = result.modes.modes[0].frequency if result.modes.modes else 10.0
    from rocketlin.analysis import prepare_loop

    ref = prepare_loop(result.loop.system, delay=result.loop.delay).response(np.array([w]))[0]
    assert view.response.at(w) == pytest.approx(ref, rel=1e-9)
    # and it differs from the default (all-mode) loop there: the truncation is visible
    (full,) = vehicle_margins(quickstart, axes=("pitch",), slices=["max-q"])
    assert abs(loop_view(full).response.at(w) - ref) > 1e-6 * abs(ref)


def test_nichols_marks_only_analysed_modes(quickstart):
    from rocketlin.report import figures as F

    options = LoopOptions(plant=PlantOptions(n_modes=1))
    (result,) = vehicle_margins(quickstart, axes=("pitch",), slices=["max-q"], options=options)
    fig = F.nichols_figure(loop_view(result), quickstart.criteria)
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert not any("bend2" in t for t in texts)


def test_render_survives_a_dying_worker(quickstart):
    """A worker process that dies mid-report: its figures are drawn in the parent, no hang."""
    import os

    from rocketlin.report.render import FigureJob, render_figures

    def die_in_worker(parent):
        if os.getpid() != parent:
            os._exit(1)
        from rocketlin.plot._mpl import new_figure

        fig = new_figure(figsize=(2, 2), layout=None)
        fig.add_subplot().plot([0, 1], [0, 1])
        return fig

    jobs = [FigureJob(f"f{i}", die_in_worker, (os.getpid(),)) for i in range(3)]
    pngs = render_figures(jobs, dpi=40, workers=2)
    assert sorted(pngs) == ["f0", "f1", "f2"] and all(
        p.startswith(b"\x89PNG") for p in pngs.values()
    )
