"""The margin quantities a report tabulates and plots against flight time.

Each :class:`MarginQuantity` reads one number from a
:class:`~rocketlin.analysis.vehicle.SliceMargins` (None where the item does not exist for the
loop, e.g. no aero crossing) and the :class:`~rocketlin.analysis.CriterionVerdict` that judges it
(None where no criterion applies). The worst bending/slosh margins are the smallest
gain-stabilised margin (dB) and the smallest phase-stabilised margin (deg) over the loop's
modes. No matplotlib here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .._frozen import value_object
from ..analysis import CriterionVerdict

__all__ = ["MarginQuantity", "MARGIN_QUANTITIES", "quantity", "worst_mode_verdict"]


def _verdict(result, name: str) -> CriterionVerdict | None:
    rep = result.report
    if rep is None:
        return None
    return next((v for v in rep.verdicts if v.name == name), None)


def _worst(result, suffix: str) -> CriterionVerdict | None:
    rep = result.report
    if rep is None:
        return None
    vs = [v for v in rep.verdicts if v.name.endswith(suffix) and v.status != "n/a"]
    return min(vs, key=lambda v: v.value) if vs else None


def worst_mode_verdict(result) -> CriterionVerdict | None:
    """The bending/slosh verdict with the least margin relative to its requirement.

    Ranked by (value − required)/|required| (failing ones first), over gain- and
    phase-stabilised modes together.

    Parameters
    ----------
    result : SliceMargins
        One loop's margins.

    Returns
    -------
    CriterionVerdict or None
        None when the loop has no mode verdict.
    """
    rep = result.report
    if rep is None:
        return None
    vs = [v for v in rep.verdicts
          if v.name.endswith((".gain_stabilised", ".phase_stabilised")) and v.status != "n/a"]  # fmt: skip
    if not vs:
        return None
    return min(vs, key=lambda v: (v.value - v.required) / (abs(v.required) or 1.0))


def _classified(attr: str) -> Callable:
    def get(result):
        rep = result.report
        if rep is None or rep.classified is None:
            return None
        return getattr(rep.classified, attr)

    return get


def _delay(result):
    rep = result.report
    return None if rep is None else rep.delay_margin


def _disk(attr: str) -> Callable:
    def get(result):
        rep = result.report
        return None if rep is None or rep.disk is None else getattr(rep.disk, attr)

    return get


def _unstable(result):
    rep = result.report
    return None if rep is None else float(rep.certificate.eigen_unstable)


@value_object
@dataclass(frozen=True)
class MarginQuantity:
    """One tabulated margin.

    Attributes
    ----------
    name : str
        Key (also the CSV column stem).
    label : str
        Human label.
    unit : str
        'dB', 'deg', 's' or '-'.
    value : callable
        SliceMargins → float or None.
    verdict : callable
        SliceMargins → CriterionVerdict or None.
    criterion : str
        The :class:`~rocketlin.vehicle.model.Criteria` field giving the requirement ('' when
        none).
    fixed_requirement : float or None
        A requirement in ``unit`` that holds whatever the verdicts say (0 unstable poles).
    """

    name: str
    label: str
    unit: str
    value: Callable
    verdict: Callable
    criterion: str = ""
    fixed_requirement: float | None = None

    def requirement(self, result=None, criteria=None) -> float | None:
        """The required value: fixed, else from the result's verdict, else from ``criteria``."""
        if self.fixed_requirement is not None:
            return self.fixed_requirement
        if result is not None:
            v = self.verdict(result)
            if v is not None:
                return float(v.required)
        if criteria is not None and self.criterion:
            return float(getattr(criteria, self.criterion))
        return None


MARGIN_QUANTITIES: tuple[MarginQuantity, ...] = (
    MarginQuantity("aero_gain_margin", "aero GM", "dB", _classified("aero_gain_margin_db"),
                   lambda r: _verdict(r, "aero_gain_margin"), "aero_gain_margin_db"),
    MarginQuantity("rigid_gain_margin", "rigid GM", "dB", _classified("rigid_gain_margin_db"),
                   lambda r: _verdict(r, "rigid_gain_margin"), "rigid_gain_margin_db"),
    MarginQuantity("rigid_phase_margin", "rigid PM", "deg", _classified("rigid_phase_margin_deg"),
                   lambda r: _verdict(r, "rigid_phase_margin"), "phase_margin_deg"),
    MarginQuantity("delay_margin", "delay margin", "s", _delay,
                   lambda r: _verdict(r, "delay_margin"), "delay_margin_s"),
    MarginQuantity("flex_gain_margin", "worst gain-stabilised mode", "dB",
                   lambda r: None if _worst(r, ".gain_stabilised") is None else _worst(r, ".gain_stabilised").value,
                   lambda r: _worst(r, ".gain_stabilised"), "flex_gain_margin_db"),
    MarginQuantity("flex_phase_margin", "worst phase-stabilised mode", "deg",
                   lambda r: None if _worst(r, ".phase_stabilised") is None else _worst(r, ".phase_stabilised").value,
                   lambda r: _worst(r, ".phase_stabilised"), "flex_phase_margin_deg"),
    MarginQuantity("disk_gain_margin", "disk GM", "dB", _disk("gain_margin_db"),
                   lambda r: _verdict(r, "disk_gain_margin"), "disk_margin_db"),
    MarginQuantity("disk_phase_margin", "disk PM", "deg", _disk("phase_margin_deg"),
                   lambda r: None, ""),
    MarginQuantity("unstable_poles", "unstable closed-loop poles", "-", _unstable,
                   lambda r: _verdict(r, "closed_loop_stable"), "", 0.0),
)  # fmt: skip


def quantity(name: str) -> MarginQuantity:
    """The :data:`MARGIN_QUANTITIES` entry called ``name``.

    Parameters
    ----------
    name : str
        Key of the quantity, e.g. ``'rigid_phase_margin'``.

    Returns
    -------
    MarginQuantity
        The entry.
    """
    for q in MARGIN_QUANTITIES:
        if q.name == name:
            return q
    from ..errors import AnalysisError

    raise AnalysisError(
        f"unknown margin quantity {name!r}; known: {[q.name for q in MARGIN_QUANTITIES]}"
    )
