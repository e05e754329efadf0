"""Batch runs: identical results whatever the executor, worker count and batch size; seeds;
incremental output that survives an interruption and resumes; failed cases recorded."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from rocketlin.dispersions import (
    DaskExecutor,
    DispersionStoreError,
    NicholsGrid,
    ProcessExecutor,
    SerialExecutor,
    case_design,
    load_results,
    run_dispersions,
    spec_from_dict,
)

SLICES = ("liftoff", "max-q")
N = 20  # per slice: 40 cases in all
OFF = NicholsGrid(enabled=False)


@pytest.fixture(scope="module")
def reference(heavy):
    vehicle, spec = heavy
    return run_dispersions(vehicle, spec, cases=N, slices=SLICES, executor=SerialExecutor(),
                           nichols=OFF)  # fmt: skip


def test_reference_run_has_every_case(reference):
    assert [(s.slice_name, s.axis) for s in reference.slices] == [(n, "pitch") for n in SLICES]
    for s in reference.slices:
        assert s.n_cases == N and list(s.cases) == list(range(N))
        assert s.nominal is not None and s.nominal["case"] == -1
        assert s.ok.all()  # every case could be built and analysed
        assert (s.unstable_poles[s.stable] == 0).all() and (s.unstable_poles[~s.stable] > 0).all()


@pytest.mark.parametrize(
    "executor, batch_size",
    [(SerialExecutor(), 3), (ProcessExecutor(max_workers=2), 4)],
    ids=["serial-batch3", "pool2-batch4"],
)
def test_same_results_whatever_executor_workers_and_batches(heavy, reference, executor, batch_size):
    """Also the reproducibility check: the serial rerun has the same seed as the reference."""
    vehicle, spec = heavy
    res = run_dispersions(vehicle, spec, cases=N, slices=SLICES, executor=executor,
                          batch_size=batch_size, nichols=OFF)  # fmt: skip
    assert res.equals(reference)


def test_dask_local_cluster_gives_the_serial_results(heavy, reference):
    distributed = pytest.importorskip("distributed")
    vehicle, spec = heavy
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster, distributed.Client(cluster, set_as_default=False) as client:  # fmt: skip
        ex = DaskExecutor(client=client)
        assert ex.workers == 2
        res = run_dispersions(vehicle, spec, cases=N, slices=SLICES, executor=ex, batch_size=5,
                              nichols=OFF)  # fmt: skip
    assert res.equals(reference)


def test_the_seed_sets_the_cases(heavy, reference):
    vehicle, spec = heavy
    ts = vehicle.slices[0]
    np.testing.assert_array_equal(case_design(spec, vehicle, ts, cases=N).draws,
                                  reference.get("liftoff").draws)  # fmt: skip
    other = case_design(spec.with_options(seed=spec.seed + 1), vehicle, ts, cases=N)
    assert not np.array_equal(other.draws, reference.get("liftoff").draws)


def test_interrupted_run_keeps_its_cases_and_resumes(heavy, reference, tmp_path):
    vehicle, spec = heavy
    out = tmp_path / "run"
    kw = dict(cases=N, slices="liftoff", executor=SerialExecutor(), batch_size=5, out=out)
    run_dispersions(vehicle, spec, **kw)
    path = out / "liftoff.pitch.jsonl"
    lines = path.read_text().splitlines(keepends=True)
    assert len(lines) == N + 1  # the nominal case and every case
    path.write_text("".join(lines[:7]) + lines[7][: len(lines[7]) // 2])  # killed mid-write
    partial = load_results(out)
    assert partial.slices[0].n_cases == 6  # 7 whole lines: nominal + 6 cases
    seen = []
    res = run_dispersions(vehicle, spec, progress=lambda d, t: seen.append((d, t)), **kw)
    assert seen[0] == (0, N - 6) and seen[-1] == (N - 6, N - 6)
    assert res.slices[0].equals(reference.get("liftoff"))
    assert set(res.slices[0].nichols.responses) == set(range(-1, N))
    w, lv = res.slices[0].nichols.responses[3]
    assert w.shape == lv.shape and np.all(np.diff(w) > 0)
    assert load_results(out).slices[0].equals(res.slices[0])


def test_random_runs_extend_and_other_runs_are_refused(heavy, reference, tmp_path):
    vehicle, spec = heavy
    out = tmp_path / "run"
    kw = dict(slices="liftoff", executor=SerialExecutor(), out=out, nichols=OFF)
    run_dispersions(vehicle, spec, cases=N // 2, **kw)
    seen = []
    res = run_dispersions(vehicle, spec, cases=N, progress=lambda d, t: seen.append(t), **kw)
    assert seen[-1] == N - N // 2
    assert res.slices[0].equals(reference.get("liftoff"))
    with pytest.raises(DispersionStoreError, match="different run"):
        run_dispersions(vehicle, spec.with_options(seed=1), cases=2, **kw)
    fresh = run_dispersions(vehicle, spec.with_options(seed=1), cases=2, resume=False, **kw)
    assert fresh.slices[0].n_cases == 2 and len(load_results(out).slices[0].cases) == 2


def test_cases_that_cannot_be_built_are_recorded_not_raised(quick):
    spec = spec_from_dict(
        {"parameters": [{"target": "thrust", "distribution": "discrete", "values": [0.0, 1.0],
                         "weights": [1.0, 0.0]}]},
        default_units="SI",
    )  # fmt: skip
    res = run_dispersions(quick, spec, cases=3, slices=1, executor=SerialExecutor(), nichols=OFF)
    s = res.slices[0]
    assert list(s.failed_cases) == [0, 1, 2] and s.fraction_passed == 0.0
    assert all("axial acceleration" in e for e in s.errors)
    assert s.nominal["status"] == "ok"
