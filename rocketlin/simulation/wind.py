"""Wind inputs of the time-domain simulation: a steady profile with shear plus 1-cosine gusts.

The wind speed w(t) (m/s) is the lateral air velocity in the simulated plane, positive in the
direction that raises the angle of attack (pitch: air moving towards the vehicle's −z side
relative to the nominal flow). As the plant's wind input is an angle of attack, the simulation
feeds α_w = arctan(w/V) with the airspeed V of the slice (the small-angle w/V of the linear model
for w ≪ V; the arctangent keeps it bounded at lift-off speeds).

- **Profile with shear**: w_s(t) piecewise linear between (time, speed) points, held constant
  outside; a profile given against flight time carries the altitude shear of the design wind
  along the trajectory (dw/dt = dw/dh · ḣ).
- **1-cosine gust**: w_g(t) = (A/2)(1 − cos(2π(t − t₀)/T)) for t₀ ≤ t ≤ t₀ + T, zero
  elsewhere: the discrete-gust shape of design criteria, U(s) = (U_ds/2)(1 − cos(πs/H)) over
  the gust distance 2H (14 CFR 25.341 for aircraft; NASA-HDBK-1001, Terrestrial Environment
  (Climatic) Criteria Handbook, 2000, for launch-vehicle ascent winds), written here in time.

w(t) = w_s(t) + Σ w_g(t). Wind files are TOML in SI (:func:`load_wind`)::

    [profile]            # optional
    times = [30.0, 60.0, 80.0]     # s
    speed = [0.0, 25.0, 10.0]      # m/s
    [[gusts]]            # optional, any number
    start = 62.0                   # s
    duration = 2.0                 # s
    amplitude = 9.0                # m/s, peak
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._frozen import frozen_array, value_object
from ..errors import VehicleDataError

__all__ = ["Gust", "WindProfile", "load_wind"]

_MIN_AIRSPEED = 1.0  # m/s: floor of V in α_w = arctan(w/V)


@value_object
@dataclass(frozen=True)
class Gust:
    """A 1-cosine gust: start t₀ (s), duration T (s), peak amplitude A (m/s).

    Parameters
    ----------
    start : float
        Start time t₀, s.
    duration : float
        Duration T (> 0), s.
    amplitude : float
        Peak amplitude A, m/s.
    """

    start: float
    duration: float
    amplitude: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.start) and self.duration > 0 and np.isfinite(self.amplitude)):
            raise VehicleDataError(
                f"gust: need a finite start (s), a duration > 0 (s) and a finite amplitude"
                f" (m/s); got {self.start!r}, {self.duration!r}, {self.amplitude!r}"
            )

    def speed(self, t: float | np.ndarray) -> np.ndarray:
        """Gust speed at ``t`` (s), m/s."""
        t = np.asarray(t, dtype=float)
        phase = (t - self.start) / self.duration
        inside = (phase >= 0.0) & (phase <= 1.0)
        return np.where(inside, 0.5 * self.amplitude * (1.0 - np.cos(2.0 * np.pi * phase)), 0.0)


@value_object
@dataclass(frozen=True)
class WindProfile:
    """Steady wind against flight time plus gusts (module docstring).

    Parameters
    ----------
    times : ndarray, shape (n,)
        s, strictly increasing (n ≥ 1); empty for no steady wind.
    speeds : ndarray, shape (n,)
        m/s.
    gusts : tuple of Gust
    """

    times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    speeds: np.ndarray = field(default_factory=lambda: np.zeros(0))
    gusts: tuple[Gust, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "times", frozen_array(self.times))
        object.__setattr__(self, "speeds", frozen_array(self.speeds))
        object.__setattr__(self, "gusts", tuple(self.gusts))
        t, w = self.times, self.speeds
        if t.ndim != 1 or w.shape != t.shape or not np.all(np.isfinite(w)):
            raise VehicleDataError(
                f"wind profile: times (n,) s and speeds (n,) m/s must match and be finite; got "
                f"{t.shape} and {w.shape}"
            )
        if np.any(np.diff(t) <= 0):
            raise VehicleDataError(f"wind profile: times must increase; got {t.tolist()} s")

    def speed(self, t: float | np.ndarray) -> np.ndarray:
        """w(t), m/s."""
        t = np.asarray(t, dtype=float)
        out = np.interp(t, self.times, self.speeds) if self.times.size else np.zeros_like(t)
        for g in self.gusts:
            out = out + g.speed(t)
        return out

    def alpha(self, t: float | np.ndarray, velocity: float | np.ndarray) -> np.ndarray:
        """Wind angle of attack arctan(w/V), rad, with V (m/s) floored at 1 m/s."""
        v = np.maximum(np.asarray(velocity, dtype=float), _MIN_AIRSPEED)
        return np.arctan2(self.speed(t), v)

    def to_dict(self) -> dict:
        """Plain-Python form."""
        return {
            "times": self.times.tolist(),
            "speeds": self.speeds.tolist(),
            "gusts": [
                {"start": g.start, "duration": g.duration, "amplitude": g.amplitude}
                for g in self.gusts
            ],
        }


def load_wind(path: str | Path) -> WindProfile:
    """Read a wind file (TOML, SI; format in the module docstring).

    Parameters
    ----------
    path : str or Path
        The wind TOML file.

    Returns
    -------
    WindProfile
        The wind profile (speeds m/s against altitude m or time s).
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise VehicleDataError(
            f"{path}: cannot read the wind file ({exc.strerror or exc})"
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise VehicleDataError(f"{path}: not valid TOML: {exc}") from None
    unknown = sorted(set(data) - {"profile", "gusts"})
    if unknown:
        raise VehicleDataError(f"{path}: unknown keys {unknown}; expected [profile], [[gusts]]")
    prof = data.get("profile", {})
    if not isinstance(prof, dict) or sorted(set(prof) - {"times", "speed"}):
        raise VehicleDataError(f"{path}: profile: expected keys times (s) and speed (m/s)")
    times = _numbers(path, "profile.times", prof.get("times", []))
    speeds = _numbers(path, "profile.speed", prof.get("speed", []))
    gusts = []
    for k, g in enumerate(data.get("gusts", [])):
        keys = {"start", "duration", "amplitude"}
        if not isinstance(g, dict) or set(g) != keys:
            raise VehicleDataError(
                f"{path}: gusts[{k}]: expected exactly the keys start (s), duration (s), "
                f"amplitude (m/s); got {sorted(g) if isinstance(g, dict) else g!r}"
            )
        vals = {key: _numbers(path, f"gusts[{k}].{key}", [g[key]])[0] for key in keys}
        gusts.append(Gust(**vals))
    try:
        return WindProfile(times=times, speeds=speeds, gusts=tuple(gusts))
    except VehicleDataError as exc:
        raise VehicleDataError(f"{path}: {exc}") from None


def _numbers(path: Path, key: str, value) -> np.ndarray:
    if not isinstance(value, list) or not all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in value
    ):
        raise VehicleDataError(f"{path}: {key}: expected a list of numbers, got {value!r}")
    return np.array(value, dtype=float)
