"""Frozen objects sent to other processes, and the BLAS thread limit of the workers."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from rocketlin.analysis.vehicle import slice_margins
from rocketlin.dispersions._blas import _openblas_controls, single_blas_thread
from rocketlin.dispersions._portable import Portable


def test_vehicle_round_trips_through_pickle(quick):
    # plain pickling skips __post_init__: arrays come back writeable; why Portable exists
    assert pickle.loads(pickle.dumps(quick)).slices[0].modes.shapes.flags.writeable
    back = pickle.loads(pickle.dumps(Portable(quick))).value
    assert type(back) is type(quick) and back.name == quick.name
    for a, b in zip(quick.slices, back.slices, strict=True):
        np.testing.assert_array_equal(a.modes.shapes, b.modes.shapes)
        assert dict(a.thrust) == dict(b.thrust)
    r1 = slice_margins(quick, quick.slices[0]).report
    r2 = slice_margins(back, back.slices[0]).report
    assert r1.classified.rigid_phase_margin_deg == r2.classified.rigid_phase_margin_deg
    with pytest.raises(TypeError):
        back.stations["x"] = None  # still frozen
    assert not back.slices[0].modes.shapes.flags.writeable


def test_single_blas_thread_sets_one_and_restores():
    controls = _openblas_controls()
    if not controls:
        pytest.skip("no OpenBLAS loaded in this process")
    before = [get() for get, _ in controls]
    with single_blas_thread():
        assert [get() for get, _ in controls] == [1] * len(controls)
        with single_blas_thread():  # nested: still one thread
            assert controls[0][0]() == 1
        assert controls[0][0]() == 1
    assert [get() for get, _ in controls] == before
