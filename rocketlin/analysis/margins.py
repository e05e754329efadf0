"""The complete margin analysis of one SISO loop: crossings, certificate, delay and disk margins,
classification and criteria, in one typed report.

Delay margin (docs/theory/margins.md): an added delay Δτ rotates L(jω) by −ωΔτ and leaves |L| unchanged,
so a closed-loop pole reaches the imaginary axis first at a gain crossover whose phase has turned
to a critical value −180° + k·360°. At a crossover with phase margin PM that takes
Δτ = (PM mod 360°)/ω (PM in rad). The delay margin is the minimum over all gain crossovers;
for crossovers with PM > 0 this is PM/ω as in docs/theory/margins.md, and crossovers with PM < 0 (which
need 360° + PM) are included because they can be the first to go.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .._frozen import value_object
from ..errors import AnalysisError
from ..linsys import LinearSystem
from ..vehicle.model import Criteria
from ._results import ToDict
from .certificate import StabilityCertificate, certify
from .classify import (
    ClassifiedMargins,
    CriterionVerdict,
    LoopModes,
    classify_margins,
    evaluate_criteria,
    explain_instability,
)
from .crossings import Crossings, crossings_and_scan
from .disk import DiskMargin, disk_from_scan
from .response import prepare_loop

__all__ = ["MarginReport", "stability_margins", "delay_margin"]


@value_object
@dataclass(frozen=True)
class MarginReport(ToDict):
    """Everything about the stability margins of one loop.

    Attributes
    ----------
    name : str
        Loop name.
    stable : bool
        Closed loop asymptotically stable (from ``certificate``). When False, the margins below
        are descriptive only and every criterion fails.
    crossings : Crossings
        All gain and phase crossovers.
    certificate : StabilityCertificate
    delay_margin : float
        s; inf when there is no gain crossover, nan when the closed loop is unstable.
    delay_margin_frequency : float
        Gain-crossover frequency (rad/s) setting the delay margin (nan if none).
    disk : DiskMargin or None
        None when the closed loop is unstable.
    classified : ClassifiedMargins or None
        None when no mode information was given.
    verdicts : tuple of CriterionVerdict
        Empty when no criteria were given.
    """

    name: str
    stable: bool
    crossings: Crossings
    certificate: StabilityCertificate
    delay_margin: float
    delay_margin_frequency: float
    disk: DiskMargin | None
    classified: ClassifiedMargins | None
    verdicts: tuple[CriterionVerdict, ...]

    @property
    def passed(self) -> bool:
        """True when the loop is stable and no verdict fails ('n/a' verdicts do not fail)."""
        return self.stable and not any(v.failed for v in self.verdicts)

    def __repr__(self) -> str:
        gm = ", ".join(f"{m:.3g}" for m in self.gain_margins_db)
        pm = ", ".join(f"{m:.3g}" for m in self.phase_margins_deg)
        return (
            f"MarginReport({self.name!r}: {'stable' if self.stable else 'UNSTABLE'}, "
            f"{'passes' if self.passed else 'FAILS'}, GM [{gm}] dB, PM [{pm}] deg, "
            f"delay margin {self.delay_margin:.3g} s, {len(self.verdicts)} verdicts)"
        )

    def _html_rows(self):
        verdict = "passes" if self.passed else "FAILS"
        stable = "stable" if self.stable else "UNSTABLE"
        suffix = f" — {stable}, {verdict}"
        if self.verdicts:
            rows = [
                (v.name, f"{v.value:.4g}", f"{v.required:.4g}", v.unit, v.status, v.note)
                for v in self.verdicts
            ]
            return suffix, rows, ("criterion", "value", "required", "unit", "status", "note")
        rows = [("GM [dB]", f"{c.margin:.4g}", f"{c.frequency:.4g}") for c in self.crossings.phase]
        rows += [("PM [deg]", f"{c.margin:.4g}", f"{c.frequency:.4g}") for c in self.crossings.gain]
        rows.append(("delay margin [s]", f"{self.delay_margin:.4g}", ""))
        return suffix, rows, ("margin", "value", "frequency [rad/s]")

    @property
    def gain_margins_db(self) -> np.ndarray:
        """GM (dB) at each phase crossover, shape (k,)."""
        return np.array([c.margin for c in self.crossings.phase])

    @property
    def phase_margins_deg(self) -> np.ndarray:
        """PM (deg) at each gain crossover, shape (k,)."""
        return np.array([c.margin for c in self.crossings.gain])


def delay_margin(crossings: Crossings) -> tuple[float, float]:
    """(delay margin s, frequency rad/s) from the gain crossovers (module docstring).

    Parameters
    ----------
    crossings : Crossings
        The loop's crossings; the gain crossovers' phase margins and frequencies are used.

    Returns
    -------
    tuple of float
        (delay margin, s; its crossover frequency, rad/s); (inf, nan) without a gain
        crossover.
    """
    best, best_w = np.inf, np.nan
    for c in crossings.gain:
        if c.frequency <= 0:
            continue
        dtau = np.radians(c.margin % 360.0) / c.frequency
        if dtau < best:
            best, best_w = float(dtau), c.frequency
    return best, best_w


def stability_margins(
    loop,
    *,
    delay: float = 0.0,
    modes: LoopModes | None = None,
    criteria: Criteria | None = None,
    dispersed: bool = False,
    omega: np.ndarray | None = None,
    method: str = "auto",
    phase_floor: float = 1e-4,
    disk_skew: float = 0.0,
) -> MarginReport:
    """Complete margin analysis of a SISO open loop L (closed loop 1 + L = 0).

    Parameters
    ----------
    loop : PreparedLoop, LinearSystem, control.StateSpace/TransferFunction or (A, B, C, D)
        Open loop broken at the actuator command.
    delay : float
        Exact delay τ in s.
    modes : LoopModes, optional
        Bending/slosh modes and the drift frequency, for the engineer classification. With
        ``criteria`` and no ``modes`` the loop is classified with no listed mode (its rigid
        margins are judged; crossings above the rigid crossover are high-frequency flex).
    criteria : Criteria, optional
        Requirements; gives pass/fail verdicts.
    dispersed : bool
        Judge gain and phase margins against the dispersed requirements of ``criteria``.
    omega : array_like, optional
        Extra frequencies (rad/s) for the initial grid.
    method : str
        Crossing search method (see :func:`find_crossings`).
    phase_floor : float
        |L| (absolute, dimensionless) below which phase crossovers are not listed.
    disk_skew : float
        Skew σ of the disk margin (dimensionless; 0: balanced).

    Returns
    -------
    MarginReport

    Examples
    --------
    L(s) = 4/(s + 1)³, an analytic case: the phase reaches −180° where 3·atan ω = 180°, at
    ω = √3 rad/s, where |L| = 4/8, so GM = 20·log10 2 = 6.02 dB; |L| = 1 at ω = √(4^(2/3) − 1)
    = 1.2328 rad/s, where PM = 180° − 3·atan(1.2328) = 27.14°.

    >>> import control
    >>> from rocketlin import stability_margins
    >>> report = stability_margins(control.tf([4.0], [1.0, 3.0, 3.0, 1.0]))
    >>> [(c.kind, round(c.frequency, 4), round(c.margin, 2)) for c in report.crossings.all]
    [('gain', 1.2328, 27.14), ('phase', 1.7321, 6.02)]
    >>> report.stable
    True
    """
    if modes is not None and not isinstance(modes, LoopModes):
        raise AnalysisError(f"modes must be a LoopModes; got {type(modes).__name__}")
    pl = prepare_loop(loop, delay=delay)
    crossings, scan = crossings_and_scan(pl, method=method, omega=omega, phase_floor=phase_floor)
    cert = certify(pl, crossings, scan)
    stable = cert.stable
    dm, dm_w = delay_margin(crossings) if stable else (np.nan, np.nan)
    disk = disk_from_scan(pl, scan, skew=disk_skew) if stable else None
    classified = None
    if modes is None and criteria is not None:
        modes = LoopModes(())  # judged loops are always classified: rigid, no listed modes
    if modes is not None:
        names = loop.states if isinstance(loop, LinearSystem) else ()  # python-control's: a count
        if modes.states is None and len(names) == pl.nstates:
            modes = dataclasses.replace(modes, states=tuple(names))
        unc = None
        if isinstance(criteria, Criteria):
            unc = {
                "bending": criteria.bending_frequency_uncertainty,
                "slosh": criteria.slosh_frequency_uncertainty,
            }
        classified = classify_margins(pl, crossings, modes, frequency_uncertainty=unc)
        if not stable:
            classified = explain_instability(classified, cert.closed_loop_poles, dt=pl.dt)
    verdicts: tuple[CriterionVerdict, ...] = ()
    if criteria is not None:
        verdicts = evaluate_criteria(
            classified,
            criteria,
            stable=stable,
            delay_margin=dm if stable else np.nan,
            disk_gain_margin_db=disk.gain_margin_db if disk is not None else np.nan,
            dispersed=dispersed,
        )
    return MarginReport(
        name=pl.name,
        stable=bool(stable),
        crossings=crossings,
        certificate=cert,
        delay_margin=float(dm),
        delay_margin_frequency=float(dm_w),
        disk=disk,
        classified=classified,
        verdicts=verdicts,
    )
