"""LinearSystem: validation, names, frequency response and python-control interop."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin import LinearSystem, ModelError


def _sys():
    return LinearSystem.from_arrays(
        [[0.0, 1.0], [-4.0, -0.4]],
        [[0.0], [1.0]],
        [[1.0, 0.0], [0.0, 1.0]],
        [[0.0], [0.0]],
        states=["bend1.q", "bend1.q.dot"],
        inputs=["tvc.pitch.delta"],
        outputs=["gyro.pitch.attitude", "gyro.pitch.rate"],
        name="plant.pitch",
    )


def test_control_view_round_trips_dotted_names():
    import control

    sys = _sys()
    view = sys.to_control()
    assert isinstance(view, control.StateSpace)
    assert view.input_labels == ["tvc:pitch:delta"]
    back = LinearSystem.from_control(view)
    assert (back.states, back.inputs, back.outputs, back.name) == (
        sys.states,
        sys.inputs,
        sys.outputs,
        sys.name,
    )
    omega = np.logspace(-1, 2, 50)
    np.testing.assert_allclose(
        view.frequency_response(omega).complex.transpose(2, 0, 1),
        sys.frequency_response(omega),
        rtol=1e-12,
    )


def test_response_equals_analytic_second_order():
    """G(s) = 1/(s² + 0.4 s + 4) for the attitude output."""
    omega = np.linspace(0.1, 10, 200)
    s = 1j * omega
    np.testing.assert_allclose(
        _sys().frequency_response(omega)[:, 0, 0], 1 / (s**2 + 0.4 * s + 4), rtol=1e-12
    )


def test_bad_systems_are_rejected():
    with pytest.raises(ModelError, match="shape"):
        LinearSystem.from_arrays(np.eye(2), np.ones((3, 1)), np.ones((1, 2)), [[0.0]])
    with pytest.raises(ModelError, match="NaN"):
        LinearSystem.from_arrays([[np.nan]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(ModelError, match="duplicate"):
        LinearSystem.from_arrays(
            np.eye(2), np.ones((2, 1)), np.ones((1, 2)), [[0.0]], states=["a", "a"]
        )
    with pytest.raises(ModelError, match="no input"):
        _sys().input_index("tvc.yaw.delta")
    arr = _sys().A
    with pytest.raises(ValueError):
        arr[0, 0] = 1.0  # read-only
