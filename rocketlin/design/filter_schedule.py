"""Filter parameters scheduled over flight time, following the tracked mode frequencies.

A single filter set shared by every slice is a compromise: the first bending frequency of a
launch vehicle typically rises by 30–50 % as propellant burns, so a notch centred on the
lift-off frequency has lost most of its depth at burnout, and a low-pass whose corner suits the
lowest bending frequency costs rigid phase at every slice where that mode sits higher. A
scheduled filter tabulates its frequency parameter against flight time (the vehicle file's
``omega = { times = [...], values = [...] }``, vehicles/README.md) so that it keeps its
relation to the mode it acts on:

- **notch** on a bending mode: ω_N(t_k) = ω_N0 · ω_m(t_k)/ω_m(t_k*), where ω_m is the tracked
  frequency of the mode nearest the notch and t_k* the slice where the notch sits closest to it
  (a notch designed on the mode stays on it, with the same depth ζ_N/ζ_D and width);
- **low-pass** (``lowpass2``, ``butterworth``): ω_f(t_k) = ω_f0 · ω_1(t_k)/min_k ω_1(t_k), with
  ω_1 the lowest bending frequency at each slice: the same attenuation ratio where the mode is
  lowest, less rigid phase loss elsewhere;
- **added notches** (``notches=("bend1", …)``): a notch of depth ``notch_depth_db`` at the
  tracked frequency of each named mode.

Modes are followed with the modal assurance criterion (:func:`rocketlin.vehicle.tracking.
track_mode_sets`), so a crossing of two modes does not move a notch onto the wrong one.
Between slices the parameter is interpolated like the gains (``interpolation``); the margins
engine checks the result at the slices and between them (:mod:`rocketlin.design.verify`).
Damping ratios are left as numbers, so the refinement still tunes them with the gains
(:class:`rocketlin.design.tuning.FilterParameters` frees numeric parameters only).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Literal

import numpy as np

from .._frozen import frozen_array, frozen_mapping
from ..errors import ModelError
from ..vehicle.model import FilterSpec, Vehicle
from ..vehicle.tracking import TrackingOptions, track_mode_sets

__all__ = ["bending_tracks", "scheduled_parameter", "schedule_filters", "is_scheduled"]

_LOWPASS = ("lowpass2", "butterworth")


def is_scheduled(spec: FilterSpec) -> bool:
    """True when any parameter of ``spec`` is tabulated against flight time."""
    return any(
        hasattr(v, "times") or (hasattr(v, "keys") and "times" in v) for v in spec.params.values()
    )


def bending_tracks(vehicle: Vehicle) -> tuple[tuple[str, ...], np.ndarray]:
    """Bending-mode tracks of ``vehicle``: labels and frequencies (n_slices, n_tracks), rad/s.

    Tracks end at configuration changes (staging). A track absent at a slice (after staging,
    mode outside a delivery) holds the value of its nearest present slice, so a schedule built
    on it is defined everywhere (a notch on it stays put where its mode does not exist).
    """
    from .schedule import configuration_breaks

    sets = [s.modes for s in vehicle.slices]
    times = np.asarray(vehicle.times, dtype=float)
    breaks = tuple(0.5 * (times[k] + times[k + 1]) for k in configuration_breaks(vehicle))
    with warnings.catch_warnings():  # ambiguities are recorded in the tracks; the design
        warnings.simplefilter("ignore")  # uses the assignment as made
        tracks = track_mode_sets(vehicle.times, sets, options=TrackingOptions(breaks=breaks))
    keep = []
    for j in range(tracks.count):
        k0 = int(np.argmax(tracks.index[:, j] >= 0))
        kinds = sets[k0].kinds or ("bending",) * len(sets[k0].labels)
        if kinds[tracks.index[k0, j]] == "bending":
            keep.append(j)
    freq = np.array(tracks.frequencies[:, keep], dtype=float)
    for j in range(freq.shape[1]):
        ok = np.isfinite(freq[:, j])
        if ok.any() and not ok.all():
            idx = np.flatnonzero(ok)
            near = idx[np.argmin(np.abs(times[:, None] - times[idx][None, :]), axis=1)]
            freq[:, j] = freq[near, j]
    return tuple(tracks.labels[j] for j in keep), freq


def _lowest_bending(vehicle: Vehicle) -> np.ndarray:
    """Lowest bending frequency of each slice, rad/s, shape (n_slices,)."""
    out = []
    for s in vehicle.slices:
        m = s.modes
        kinds = m.kinds or ("bending",) * len(m.labels)
        f = [w for w, k in zip(m.frequencies, kinds, strict=True) if k == "bending"]
        out.append(min(f) if f else np.nan)
    out = np.asarray(out, dtype=float)
    if np.all(np.isnan(out)):
        return out
    return np.where(np.isnan(out), np.nanmin(out), out)


def scheduled_parameter(
    times: Sequence[float],
    values: Sequence[float],
    *,
    interpolation: Literal["linear", "pchip"] = "linear",
) -> object:
    """The vehicle-file form of a parameter tabulated against flight time (read-only mapping
    ``times`` (n,) s, ``values`` (n,), ``interpolation``, ``outside='hold'``)."""
    t = np.asarray(times, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.ndim != 1 or v.shape != t.shape or not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise ModelError(
            f"scheduled_parameter: need positive finite values of shape {t.shape}; got {v}"
        )
    return frozen_mapping(
        {
            "times": frozen_array(t),
            "values": frozen_array(v),
            "interpolation": interpolation,
            "outside": "hold",
        }
    )


def schedule_filters(
    vehicle: Vehicle,
    filters: Sequence[FilterSpec],
    *,
    notches: Sequence[str] = (),
    notch_depth_db: float = 20.0,
    notch_zeta_den: float = 0.5,
    interpolation: Literal["linear", "pchip"] = "linear",
    match_ratio: float = 1.3,
) -> tuple[FilterSpec, ...]:
    """Filters whose frequencies follow the tracked bending modes (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
    filters : sequence of FilterSpec
        Fixed-parameter filters (already scheduled ones are kept as they are).
    notches : sequence of str
        Mode labels (``'bend1'`` or a full track label ``'bend1.pitch'``) to add a notch on.
    notch_depth_db : float
        Depth of an added notch at its centre, dB (ζ_N = ζ_D·10^(−depth/20)).
    notch_zeta_den : float
        Width parameter ζ_D of an added notch.
    interpolation : {"linear", "pchip"}
    match_ratio : float
        A notch follows a bending track only if it lies within this frequency ratio of it at
        some slice; otherwise (e.g. a slosh notch) it is kept fixed.

    Returns
    -------
    tuple of FilterSpec
        The input filters (scheduled where they act on a bending mode), then the added notches.

    Raises
    ------
    ModelError
        A named mode has no track, or an invalid depth/width.
    """
    if not notch_depth_db > 0 or not notch_zeta_den > 0:
        raise ModelError(
            f"schedule_filters: notch_depth_db and notch_zeta_den must be > 0;"
            f" got {notch_depth_db!r}, {notch_zeta_den!r}"
        )
    times = np.asarray(vehicle.times, dtype=float)
    labels, freq = bending_tracks(vehicle)
    out = []
    for f in filters:
        omega = f.params.get("omega")
        if is_scheduled(f) or not isinstance(omega, int | float) or not vehicle.slices:
            out.append(f)
            continue
        if f.kind in _LOWPASS:
            low = _lowest_bending(vehicle)
            values = float(omega) * low / float(np.min(low))
        elif f.kind == "notch" and freq.size:
            dist = np.abs(np.log(freq / float(omega)))
            k, j = np.unravel_index(int(np.nanargmin(dist)), dist.shape)
            if dist[k, j] > np.log(match_ratio):
                out.append(f)
                continue
            values = float(omega) * freq[:, j] / freq[k, j]
        else:
            out.append(f)
            continue
        params = dict(f.params)
        params["omega"] = scheduled_parameter(times, values, interpolation=interpolation)
        out.append(FilterSpec(kind=f.kind, params=params, path=f.path, name=f.name))
    for name in notches:
        j = next((i for i, lb in enumerate(labels) if lb == name or lb.split(".")[0] == name),
                 None)  # fmt: skip
        if j is None:
            raise ModelError(
                f"schedule_filters: no bending track called {name!r}; tracks: {list(labels)}"
            )
        zn = notch_zeta_den * 10.0 ** (-notch_depth_db / 20.0)
        out.append(
            FilterSpec(
                kind="notch",
                params={
                    "omega": scheduled_parameter(times, freq[:, j], interpolation=interpolation),
                    "zeta_num": zn,
                    "zeta_den": float(notch_zeta_den),
                },
                path="command",
                name=f"notch {labels[j].split('.')[0]}",
            )
        )
    return tuple(out)
