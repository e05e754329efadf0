"""Starting points of a vehicle design: rigid placements, automatic filters, a global search.

* :func:`placement_candidates` — PD (or PID) placements from the targets of
  :class:`~rocketlin.design.vehicle_design.DesignTargets`, or a grid of (ω_c, ζ) when no ω_c is
  given (:mod:`rocketlin.design.rigid`).
* :func:`auto_filters` — a low-pass gain-stabilising the bending modes above a chosen one,
  within a bound on the rigid PM loss, and a notch on the slosh mode that fails worst
  (:mod:`rocketlin.design.filter_design`).
* :func:`global_filters` — differential evolution (Storn & Price, "Differential evolution — a
  simple and efficient heuristic for global optimization over continuous spaces", J. Global
  Optim. 11, 1997; scipy) of the free filter parameters and one loop's gains on the surrogate:
  the local refinement that follows is sensitive to where it starts.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..vehicle.model import AxisGains, FilterSpec
from .channels import LoopChannels
from .filter_design import design_lowpass, design_notch
from .law import DesignLaw
from .rigid import RigidPlant, place_pd, place_pid
from .surrogate import grid_margins
from .tuning import FilterParameters, GainStructure

__all__ = ["placement_candidates", "auto_filters", "global_filters"]


def placement_candidates(rigid: RigidPlant, targets) -> list[AxisGains]:
    """Placements to start from: the target (ω_c, ζ), or a grid of ω_c from
    max(ω_min, 1.1√μ_α) to 4 rad/s and ζ ∈ {0.5, 0.8, 1.1} when no ω_c is given.

    Parameters
    ----------
    rigid : RigidPlant
        Rigid-body parameters μ_α (1/s²) and μ_c (1/s²) of the slice and axis.
    targets : DesignTargets
        The rigid targets (ω_c rad/s, ζ, ω_i rad/s).

    Returns
    -------
    list of AxisGains
        PD or PID gains of each placement.
    """
    if targets.omega_c is not None:
        pairs = [(targets.omega_c, targets.zeta)]
    else:
        root = np.sqrt(max(rigid.mu_alpha, 0.0))
        lo = max(targets.min_frequency * 1.2, 1.1 * root, 0.4)
        freqs = np.geomspace(lo, max(4.0, 2 * lo), 6)
        pairs = [(w, z) for w in freqs for z in (0.5, 0.8, 1.1)]
    out = []
    for w, z in pairs:
        if targets.omega_i is not None:
            out.append(place_pid(rigid, omega_c=w, zeta=z, omega_i=targets.omega_i))
        else:
            out.append(place_pd(rigid, omega_c=w, zeta=z))
    return out


def auto_filters(
    channels: Sequence[LoopChannels],
    placements: Sequence[AxisGains],
    criteria,
    *,
    structure: GainStructure,
    keep_phase_stabilised: int = 0,
    max_loss: float = 25.0,
) -> tuple[tuple[FilterSpec, ...], tuple[str, ...]]:
    """A starting filter set (module docstring) and notes on what was chosen.

    A low-pass gain-stabilises the bending modes above the ``keep_phase_stabilised`` lowest
    distinct ones (0: all), costing at most ``max_loss`` degrees of rigid PM at the placements'
    crossovers (no low-pass otherwise); a notch is added on the slosh mode that fails worst.

    Parameters
    ----------
    channels : sequence of LoopChannels
        The unit-gain channels of the loop at each design slice (:func:`loop_channels`).
    placements : sequence of AxisGains
        Rigid placement at each slice, same order.
    criteria : Criteria
        Required margins (dB, deg, s).
    structure : GainStructure
        Which gains are free.
    keep_phase_stabilised : int
        Number of lowest distinct bending modes left phase-stabilised (0: gain-stabilise
        all).
    max_loss : float
        Largest rigid phase-margin loss of the low-pass, deg.
    """
    notes = []
    laws = [
        DesignLaw(structure.gains(structure.values(g), ch.rigid), ())
        for ch, g in zip(channels, placements, strict=True)
    ]
    filters: tuple[FilterSpec, ...] = ()

    def base(name: str) -> str:  # "bend1.pitch" and "bend1.yaw" are the same mode number
        return name.split(".")[0]

    bending = [m for ch in channels for m in ch.modes.modes if m.kind == "bending"]
    order = sorted({base(m.name) for m in bending},
                   key=lambda b: min(m.frequency for m in bending if base(m.name) == b))  # fmt: skip
    keep = set(order[:keep_phase_stabilised])
    targets = [m.frequency for m in bending if base(m.name) not in keep]
    if targets:
        above = 0.6 * min(targets)
        lp = design_lowpass(channels, laws, criteria, above=above, name="bending",
                            max_phase_loss_deg=max_loss, limit_loss=True)  # fmt: skip
        filters = (lp.spec,)
        notes.append(
            f"low-pass {lp.spec.params['omega']:.2f} rad/s gain-stabilising the modes above"
            f" {above:.1f} rad/s (max rigid PM loss {lp.max_phase_loss_deg:.1f}°,"
            f" {'met' if lp.feasible else 'not all met'})"
        )
    laws = [DesignLaw(law.gains, filters) for law in laws]
    worst: dict[str, float] = {}
    for ch, law in zip(channels, laws, strict=True):
        gm = grid_margins(ch, law, criteria)
        kinds = {m.name: m.kind for m in ch.modes.modes}
        for v in gm.verdicts:
            name = v.name.rsplit(".", 1)[0]
            if kinds.get(name) == "slosh" and v.slack < 0:
                worst[name] = min(worst.get(name, 0.0), v.slack)
    if worst:
        mode = min(worst, key=worst.get)
        use = [(ch, law) for ch, law in zip(channels, laws, strict=True)
               if any(m.name == mode for m in ch.modes.modes)]  # fmt: skip
        nd = design_notch(
            [c for c, _ in use], [lw for _, lw in use], criteria, mode=mode, name="slosh"
        )
        filters = (*filters, nd.spec)
        notes.append(f"notch on {mode}: {nd.note}")
    return filters, tuple(notes)


def global_filters(
    channels: LoopChannels,
    fparams: FilterParameters,
    structure: GainStructure,
    criteria,
    gains0: np.ndarray,
    *,
    min_frequency: float = 0.3,
    zeta_range: tuple[float, float] = (0.3, 2.0),
    seed: int = 0,
    maxiter: int = 40,
    popsize: int = 10,
) -> tuple[FilterSpec, ...]:
    """Filter parameters maximising one loop's surrogate merit (capped by the placement slacks)
    over the free filter parameters and the loop's gains, by differential evolution (Storn &
    Price 1997; scipy), deterministic for a given ``seed``.

    Parameters
    ----------
    channels : LoopChannels
        The loop's unit-gain channels at one slice.
    fparams : FilterParameters
        The filters and their free parameters (with bounds).
    structure : GainStructure
        Which gains are free.
    criteria : Criteria
        Required margins (dB, deg, s).
    gains0 : ndarray, shape (n_free,)
        Starting free gains, linear values.
    min_frequency : float
        Floor on the rigid closed-loop natural frequency, rad/s.
    zeta_range : (float, float)
        Bounds on the rigid closed-loop damping ratio (dimensionless).
    seed : int
        Seed of the differential evolution.
    maxiter : int
        Generations of the differential evolution.
    popsize : int
        Population size multiplier of the differential evolution.

    Returns
    -------
    tuple of FilterSpec
        The filters at the best parameters.
    """
    from scipy.optimize import differential_evolution

    from .refine import placement_slacks

    nf = fparams.size
    lg0 = np.log(np.asarray(gains0, dtype=float))
    bounds = [*zip(fparams.lower, fparams.upper, strict=True)] + [
        (v - np.log(10.0), v + np.log(10.0)) for v in lg0
    ]

    def score(x):
        g = structure.gains(np.exp(x[nf:]), channels.rigid)
        gm = grid_margins(channels, DesignLaw(g, fparams.specs(x[:nf])), criteria)
        m = gm.merit
        if gm.stable:
            m = min(m, float(placement_slacks(channels.rigid, g, min_frequency, zeta_range).min()))
        return -m

    x0 = np.concatenate([fparams.x0, lg0])
    res = differential_evolution(score, bounds, x0=x0, seed=seed, maxiter=maxiter,
                                 popsize=popsize, tol=1e-6, polish=False)  # fmt: skip
    best = res.x if res.fun <= score(x0) else x0
    return fparams.specs(best[:nf])
