"""Rigid-body summary figures of a time slice and the controller lines (what ``rocketlin validate``
prints, and the gains line of the reports).

Whole-vehicle quantities from the slice data (docs/theory/plant.md; Greensite, NASA CR-820 series):
l_α = x_cp − x_cg (c.p. forward of c.g.), l_c = x_cg − x_g (gimbal aft of c.g., thrust-weighted
over gimballed engines), μ_α = N_α·l_α/I_yy (aero instability, 1/s²; > 0 unstable) and
μ_c = T_c·l_c/I_yy (control effectiveness, 1/s²), with T_c the gimballed thrust.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._frozen import value_object
from .model import AxisGains, ControllerSpec, TimeSlice, Vehicle
from .schema import DRIFT_GAINS, GAIN_UNITS

__all__ = ["SliceSummary", "slice_summary", "gains_text", "controller_lines"]


@value_object
@dataclass(frozen=True)
class SliceSummary:
    """Summary of one slice. Units: s, kg, m, 1/s², N, Hz.

    ``control_thrust`` T_c is the thrust of the gimballed engines firing at the slice,
    ``total_thrust`` F that of every engine; ``form`` how the file gave the slice.

    Parameters
    ----------
    t : float
        Flight time, s.
    label : str
        Slice label.
    mass : float
        Mass, kg.
    x_cg : float
        Axial c.g. station, m.
    mu_alpha : float
        Aerodynamic moment coefficient μ_α, 1/s².
    mu_c : float
        Control moment coefficient μ_c, 1/s².
    axial_acceleration : float
        a_x = (F − D)/m, m/s².
    control_thrust : float
        T_c, N.
    total_thrust : float
        F, N.
    drag : float
        Axial aerodynamic force D, N.
    form : str
        'physical' or 'coefficients'.
    mode_frequencies_hz : tuple of float
        Bending-mode frequencies, Hz.
    slosh_frequencies_hz : tuple of (str, float)
        Tank name and slosh frequency, Hz.
    """

    t: float
    label: str
    mass: float
    x_cg: float
    mu_alpha: float
    mu_c: float
    axial_acceleration: float
    control_thrust: float
    total_thrust: float
    drag: float
    form: str
    mode_frequencies_hz: tuple[float, ...]
    slosh_frequencies_hz: tuple[tuple[str, float], ...]

    def to_dict(self) -> dict:
        """Plain-Python form (JSON-ready)."""
        return {
            "t": self.t,
            "label": self.label,
            "mass": self.mass,
            "x_cg": self.x_cg,
            "mu_alpha": self.mu_alpha,
            "mu_c": self.mu_c,
            "axial_acceleration": self.axial_acceleration,
            "control_thrust": self.control_thrust,
            "total_thrust": self.total_thrust,
            "drag": self.drag,
            "form": self.form,
            "mode_frequencies_hz": list(self.mode_frequencies_hz),
            "slosh_frequencies_hz": dict(self.slosh_frequencies_hz),
        }


def slice_summary(vehicle: Vehicle, s: TimeSlice) -> SliceSummary:
    """Rigid-body figures of ``s`` (pitch plane, whole-vehicle mass properties).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    s : TimeSlice
        The slice.

    Returns
    -------
    SliceSummary
        Its rigid-body figures.
    """
    x_cg = float(s.mass.cg[0])
    i_yy = float(s.mass.inertia[1, 1])
    gimballed = [(vehicle.engine(n), f) for n, f in s.thrust.items() if vehicle.engine(n).gimballed]
    t_c = sum(f for _, f in gimballed)
    moment = sum(f * (x_cg - e.position[0]) for e, f in gimballed)
    mu_alpha = s.aero.n_alpha * (s.aero.x_cp - x_cg) / i_yy
    freqs = tuple(sorted(float(w) / (2 * np.pi) for w in s.modes.frequencies))
    return SliceSummary(
        t=s.t,
        label=s.name,
        mass=s.mass.mass,
        x_cg=x_cg,
        mu_alpha=float(mu_alpha),
        mu_c=float(moment / i_yy) if t_c else 0.0,
        axial_acceleration=float(s.axial_acceleration),
        control_thrust=float(t_c),
        total_thrust=float(s.total_thrust),
        drag=float(s.drag),
        form=s.form,
        mode_frequencies_hz=freqs,
        slosh_frequencies_hz=tuple((st.tank, st.frequency / (2 * np.pi)) for st in s.slosh),
    )


def gains_text(gains: AxisGains) -> str:
    """One line of an axis's gains with their SI units: kp, kd, ki, ka always, then the drift
    gains (kv, kpos, kvel) when any is non-zero.

    Parameters
    ----------
    gains : AxisGains
        SI, as the model holds them.
    """
    text = ", ".join(
        f"{k} {getattr(gains, k):.4g} {GAIN_UNITS[k]}" for k in ("kp", "kd", "ki", "ka")
    )
    if any(getattr(gains, k) for k in DRIFT_GAINS):
        text += "; drift " + ", ".join(
            f"{k} {getattr(gains, k):.4g} {GAIN_UNITS[k]}" for k in DRIFT_GAINS
        )
    return text


def controller_lines(spec: ControllerSpec) -> tuple[str, ...]:
    """The controller as ``validate`` prints it: the sensors each gain reads, then per axis the
    fixed gains (:func:`gains_text`) and the scheduled gains with their range (SI units).

    Parameters
    ----------
    spec : ControllerSpec
        The vehicle's controller.
    """
    sensors = [f"attitude {spec.attitude_sensor}" if spec.attitude_sensor else "no attitude sensor"]
    if spec.rate_blend:
        sensors.append("rate " + " + ".join(f"{w:g}·{k}" for k, w in spec.rate_blend.items()))
    if spec.accelerometer:
        sensors.append(f"accelerometer {spec.accelerometer} (ka, kv)")
    if spec.navigation:
        sensors.append(f"navigation {spec.navigation} (kpos, kvel)")
    lines = ["controller: " + ", ".join(sensors) + f"; {len(spec.filters)} filters"]
    sched = spec.schedule
    axes = dict.fromkeys([*spec.axes, *(sched.gains if sched is not None else ())])
    for axis in axes:
        fixed = spec.axes.get(axis, AxisGains())
        line = f"  {axis}: {gains_text(fixed)}"
        table = sched.gains.get(axis, {}) if sched is not None else {}
        if table:
            ranges = ", ".join(
                f"{k} {float(min(v)):.4g}…{float(max(v)):.4g} {GAIN_UNITS.get(k, '')}"
                for k, v in table.items()
            )
            line += (
                f"\n  {axis} scheduled ({sched.interpolation}, {len(sched.times)} breakpoints):"
                f" {ranges}"
            )
        lines.append(line)
    return tuple(lines)
