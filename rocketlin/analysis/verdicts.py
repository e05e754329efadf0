"""Criteria verdicts of a classified loop: pass, fail, n/a or descriptive (docs/theory/margins.md).

**No false pass** (:func:`evaluate_criteria`): each verdict has a ``status`` 'pass', 'fail' or
'n/a'. A required margin that is absent or not finite fails with its reason; 'n/a' is used only
where the criterion cannot apply, and the note names the rule. An unstable closed loop fails
``closed_loop_stable`` and the others are marked descriptive.

The margins judged here are classified by :mod:`rocketlin.analysis.classify` (which re-exports
both names); this module only compares them with the requirements of a
:class:`~rocketlin.vehicle.model.Criteria`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._frozen import value_object
from ..errors import AnalysisError
from ..vehicle.model import Criteria
from ._results import ToDict

if TYPE_CHECKING:
    from .classify import ClassifiedMargins

__all__ = ["CriterionVerdict", "evaluate_criteria"]


@value_object
@dataclass(frozen=True)
class CriterionVerdict(ToDict):
    """One criterion checked.

    ``status`` is 'pass' (``value`` meets ``required``, both in ``unit``), 'fail', 'n/a' (the
    criterion cannot apply to this loop; ``note`` names the rule) or 'descriptive' (the closed
    loop is unstable: the number describes the loop but is no margin; ``closed_loop_stable``
    fails). ``passed`` is True only for 'pass'.

    Attributes
    ----------
    name : str
        Criterion name, e.g. ``rigid_phase_margin`` or ``bend1.pitch.gain_stabilised``.
    value : float
        The loop's value, in ``unit`` (nan when absent).
    required : float
        The required value, in ``unit``.
    unit : str
        Unit of ``value`` and ``required`` ('dB', 'deg', 's', 'rad/s' or '-').
    passed : bool
        True when the criterion is met.
    note : str
        Why the verdict is what it is (the rule for 'n/a', the reason of a fail).
    status : {'pass', 'fail', 'n/a', 'descriptive'}
        Default ('') from ``passed``.
    """

    name: str
    value: float
    required: float
    unit: str
    passed: bool
    note: str = ""
    status: str = ""

    def __post_init__(self) -> None:
        if not self.status:
            object.__setattr__(self, "status", "pass" if self.passed else "fail")
        if self.status not in ("pass", "fail", "n/a", "descriptive"):
            raise AnalysisError(
                f"verdict status must be pass, fail, n/a or descriptive; got {self.status!r}"
            )

    @property
    def failed(self) -> bool:
        """True when the criterion fails ('n/a' and 'descriptive' do not)."""
        return self.status == "fail"


def evaluate_criteria(
    classified: ClassifiedMargins | None,
    criteria: Criteria,
    *,
    stable: bool,
    delay_margin: float | None = None,
    disk_gain_margin_db: float | None = None,
    dispersed: bool = False,
) -> tuple[CriterionVerdict, ...]:
    """Verdict of each criterion (nominal values, or the dispersed ones with ``dispersed``).

    No false pass: a required margin that is absent or not finite fails with its reason; 'n/a'
    only where the criterion cannot apply, with the rule in the note. When the closed loop is
    unstable, ``closed_loop_stable`` fails and every other verdict is 'descriptive'.

    Parameters
    ----------
    classified : ClassifiedMargins or None
        The loop's classified margins (None: every margin criterion fails as absent).
    criteria : Criteria
        Required margins (dB, deg, s, rad/s).
    stable : bool
        Closed-loop stability from the certificate.
    delay_margin : float or None
        Delay margin of the loop, s.
    disk_gain_margin_db : float or None
        Disk gain margin of the loop, dB.
    dispersed : bool
        Check against the dispersed requirements (``Criteria.dispersed_*``) instead of the
        nominal ones.

    Returns
    -------
    tuple of CriterionVerdict
        One verdict per criterion that has a requirement.
    """
    if not isinstance(criteria, Criteria):
        raise AnalysisError(f"criteria must be a rocketlin Criteria; got {type(criteria).__name__}")
    gm_req = criteria.dispersed_gain_margin_db if dispersed else None
    pm_req = criteria.dispersed_phase_margin_deg if dispersed else None

    def pick(dispersed_req: float | None, nominal: float) -> float:
        # a dispersed requirement of 0 is a requirement, not "unset"
        return nominal if dispersed_req is None else dispersed_req

    # (name, value, required, unit, note, status or None: compare)
    items: list[tuple[str, float, float, str, str, str | None]] = []
    items.append(("closed_loop_stable", 1.0 if stable else 0.0, 1.0, "-",
                  "" if stable else "closed loop unstable: the other numbers are descriptive",
                  None))  # fmt: skip
    if classified is None:
        for name, req, unit in (
            ("aero_gain_margin", pick(gm_req, criteria.aero_gain_margin_db), "dB"),
            ("rigid_gain_margin", pick(gm_req, criteria.rigid_gain_margin_db), "dB"),
            ("rigid_phase_margin", pick(pm_req, criteria.phase_margin_deg), "deg"),
        ):
            items.append((name, np.nan, req, unit, "not classified: no margin to judge", "fail"))
    else:
        c = classified
        has_x = c.rigid_crossover is not None
        aero_req = pick(gm_req, criteria.aero_gain_margin_db)
        if c.aero_gain_margin_db is not None:
            note = "gain reduction"
            if np.isinf(c.aero_gain_margin_db):
                note = "integrator at DC: infinite gain margin at ω = 0"
            note = "" if note == "gain reduction" else note
            items.append(("aero_gain_margin", c.aero_gain_margin_db, aero_req, "dB", note, None))
        elif not has_x:
            items.append(("aero_gain_margin", np.nan, aero_req, "dB",
                          "undetermined: no rigid gain crossover found", "fail"))  # fmt: skip
        else:
            items.append(("aero_gain_margin", np.nan, aero_req, "dB",
                          "n/a: no phase crossover with |L| > 1 below the rigid crossover (no gain"
                          " reduction destabilises the loop)", "n/a"))  # fmt: skip
        rgm_req = pick(gm_req, criteria.rigid_gain_margin_db)
        if c.rigid_gain_margin_db is not None:
            items.append(("rigid_gain_margin", c.rigid_gain_margin_db, rgm_req, "dB", "", None))
        elif not has_x:
            items.append(("rigid_gain_margin", np.nan, rgm_req, "dB",
                          "undetermined: no rigid gain crossover found", "fail"))  # fmt: skip
        elif c.phase_crossovers_above_crossover == 0:
            items.append(("rigid_gain_margin", np.inf, rgm_req, "dB",
                          "no phase crossover above the rigid crossover: infinite gain-increase"
                          " margin", None))  # fmt: skip
        else:
            items.append(("rigid_gain_margin", np.nan, rgm_req, "dB",
                          "n/a: every phase crossover above the rigid crossover lies in a mode"
                          " lobe and is judged with that mode", "n/a"))  # fmt: skip
        pm_r = pick(pm_req, criteria.phase_margin_deg)
        if c.rigid_phase_margin_deg is None:
            items.append(("rigid_phase_margin", np.nan, pm_r, "deg",
                          "no rigid gain crossover found", "fail"))  # fmt: skip
        else:
            items.append(("rigid_phase_margin", c.rigid_phase_margin_deg, pm_r, "deg", "", None))
        for m in c.modes:
            bend = m.kind == "bending"
            g_req = pick(
                gm_req, criteria.flex_gain_margin_db if bend else criteria.slosh_gain_margin_db
            )
            p_req = pick(pm_req, criteria.flex_phase_margin_deg if bend
                         else criteria.slosh_phase_margin_deg)  # fmt: skip
            unc = ""
            if m.uncertainty > 0:
                unc = (f"worst case over ±{100 * m.uncertainty:g} % frequency (×{m.worst_scale:.4f});"
                       f" nominal {m.margin:.2f}")  # fmt: skip
            value = m.worst_margin if m.uncertainty > 0 else m.margin
            if m.stabilisation == "none":
                items.append((f"{m.name}.gain_stabilised", np.nan, g_req, "dB", f"n/a: {m.note}",
                              "n/a"))  # fmt: skip
            elif m.stabilisation == "gain":
                items.append((f"{m.name}.gain_stabilised", value, g_req, "dB", unc, None))
            else:
                note = "; ".join(x for x in (unc, "the lobe encircles the critical point"
                                             if m.margin < 0 else "") if x)  # fmt: skip
                items.append((f"{m.name}.phase_stabilised", value, p_req, "deg", note, None))
                if np.isfinite(m.gain_margin_db):
                    items.append((f"{m.name}.lobe_gain_margin", m.gain_margin_db, g_req, "dB",
                                  "phase crossover of the lobe below 0 dB", None))  # fmt: skip
        f = c.flex
        if f.phase_margin_deg is not None:
            items.append(("high_frequency_flex.phase_margin", f.phase_margin_deg,
                          pick(pm_req, criteria.flex_phase_margin_deg), "deg",
                          f"gain crossover outside every mode lobe at {f.phase_frequency:.4g} rad/s",
                          None))  # fmt: skip
        if f.gain_margin_db is not None:
            items.append(("high_frequency_flex.gain_margin", f.gain_margin_db,
                          pick(gm_req, criteria.flex_gain_margin_db), "dB",
                          f"phase crossover outside every mode lobe at {f.gain_frequency:.4g} rad/s",
                          None))  # fmt: skip
    if delay_margin is not None:
        dm_note = "" if np.isfinite(delay_margin) or delay_margin > 0 else "delay margin not found"
        items.append(("delay_margin", delay_margin, criteria.delay_margin_s, "s", dm_note, None))
    if disk_gain_margin_db is not None:
        items.append(("disk_gain_margin", disk_gain_margin_db, criteria.disk_margin_db, "dB", "",
                      None))  # fmt: skip
    out = []
    for name, value, req, unit, note, status in items:
        value = float(value)
        if status is None:
            if np.isnan(value):
                status = "fail"
                note = (note + "; " if note else "") + "margin not found"
            else:
                status = "pass" if value >= req else "fail"
        if not stable and name != "closed_loop_stable":
            status = "descriptive"
            note = (note + "; " if note else "") + "closed loop unstable: descriptive only"
        out.append(CriterionVerdict(name, value, float(req), unit, status == "pass", note, status))
    return tuple(out)
