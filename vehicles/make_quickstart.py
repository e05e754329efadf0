"""Generate ``vehicles/quickstart.toml``: a small single-stage vehicle for first steps and fast tests.

A 20 m, 1.2 m diameter sounding-rocket-class vehicle (≈ 24 t at liftoff) with one gimballed
engine, one propellant tank with a sloshing mode, an IMU and one rate gyro, at three flight times.
Mass properties and the two bending modes per plane come from one free-free beam
(``rocketlin.structures``) of the reduced body (slosh mass and gimballed engine removed); the
whole-vehicle mass properties add them back. The flight conditions of the three slices are
stated, not integrated (the heavy launcher's generator integrates a trajectory). Slosh: the
flat-bottom cylinder model of ``make_heavy_launcher.py`` (Abramson, NASA SP-106).

Written in SI with x forward and station-shape mode files. The preliminary rigid-body PD
placement is then replaced by the controller ``rocketlin design --method convex --notch bend1``
produces (gain schedule, low-pass and a bend1 notch scheduled on the tracked bending
frequency), checked against the vehicle's criteria — with a
minimum rigid crossover of 1 rad/s from lift-off and 1.5 rad/s in the ascent — at every slice
and mid-point.
Run: ``python vehicles/make_quickstart.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import tomli_w

from rocketlin.structures import (
    BeamModel,
    PointMass,
    free_free_modes,
    mass_properties,
    sample_modes,
)
from rocketlin.units import unit_system
from rocketlin.vehicle import FEMBody
from rocketlin.vehicle.modefiles import write_station_modes

XI1 = 1.8412
LENGTH, RADIUS = 20.0, 0.6
DRY_PER_LENGTH = 250.0  # kg/m
EI = 70e9 * np.pi * RADIUS**3 * 0.004  # N·m²
TANK = (4.0, 16.0)  # m aft of the nose: top, bottom
PROPELLANT = 18_000.0  # kg at liftoff
ENGINE = {"mass": 300.0, "cg_offset": 0.4, "inertia_gimbal": 80.0, "gimbal": 19.5}
THRUST = 4.0e5  # N
BURN = 70.0  # s
SLICES = [  # label, t s, Mach, q̄ Pa, V m/s, drag N
    ("liftoff", 1.0, 0.01, 10.0, 4.0, 0.0),
    ("max-q", 35.0, 1.3, 28_000.0, 420.0, 15_000.0),
    ("burnout", 65.0, 3.5, 6_000.0, 1150.0, 3_000.0),
]


def _slosh(frac: float, a_x: float) -> tuple[float, float, float, float]:
    """(slosh mass kg, fixed mass kg, station aft of nose m, ω rad/s) of the tank at fill ``frac``."""
    top, bottom = TANK
    m_liq = PROPELLANT * frac
    h = (bottom - top) * frac
    m_s = m_liq * 2 * RADIUS * np.tanh(XI1 * h / RADIUS) / (XI1 * (XI1**2 - 1) * h)
    omega = np.sqrt(a_x * XI1 / RADIUS * np.tanh(XI1 * h / RADIUS))
    station = bottom - h / 2 - (h / 2 - 2 * RADIUS / XI1 * np.tanh(XI1 * h / (2 * RADIUS)))
    return m_s, m_liq - m_s, station, omega


def build(out: Path) -> Path:
    """Write the quick-start vehicle file and its mode files next to ``out``."""
    out = Path(out)
    mode_dir = out.parent / f"{out.stem}_modes"
    mode_dir.mkdir(parents=True, exist_ok=True)
    stations = {
        "nose": 0.0,
        "imu": 2.0,
        "gyro": 2.5,
        "tank": 0.5 * sum(TANK),
        "gimbal": ENGINE["gimbal"],
    }
    nodes = np.round(np.arange(0.0, LENGTH + 0.25, 0.5), 6)
    mid = 0.5 * (nodes[1:] + nodes[:-1])
    slices = []
    kp, kd = [], []
    for label, t, mach, qbar, velocity, drag in SLICES:
        frac = 1.0 - t / BURN
        mass_guess = 24_000.0
        for _ in range(3):  # a_x depends on the mass, the slosh split on a_x only through ω
            a_x = (THRUST - drag) / mass_guess
            m_s, m_fixed, s_slosh, omega = _slosh(frac, a_x)
            mpl = np.full(mid.size, DRY_PER_LENGTH)
            liquid = (mid >= TANK[1] - (TANK[1] - TANK[0]) * frac) & (mid < TANK[1])
            mpl[liquid] += m_fixed / (0.5 * np.count_nonzero(liquid))
            beam = BeamModel(
                x=-nodes,
                mass_per_length=mpl,
                ei_y=EI,
                point_masses=(PointMass(x=-1.0, mass=600.0, name="payload"),),
            )
            mp = mass_properties(beam)
            points = [(m_s, -s_slosh), (ENGINE["mass"], -(ENGINE["gimbal"] + ENGINE["cg_offset"]))]
            mass = mp.mass + sum(m for m, _ in points)
            mass_guess = mass
        cg_x = (mp.mass * mp.cg[0] + sum(m * x for m, x in points)) / mass
        i_lat = (
            mp.inertia[1, 1]
            + mp.mass * (mp.cg[0] - cg_x) ** 2
            + sum(m * (x - cg_x) ** 2 for m, x in points)
        )
        i_lat += ENGINE["inertia_gimbal"] - ENGINE["mass"] * ENGINE["cg_offset"] ** 2
        inertia = np.diag([mp.inertia[0, 0] + 0.5 * m_s * RADIUS**2, i_lat, i_lat])
        modes = free_free_modes(beam, n_modes_per_plane=2)
        mode_set = sample_modes(
            modes, {n: -s for n, s in stations.items()}, body=FEMBody(False, False), damping=0.005
        )
        path = mode_dir / f"t{int(t):03d}.toml"
        write_station_modes(path, mode_set, units=unit_system("SI"))
        cn_alpha, x_cp = 2.8, -6.0
        n_alpha = qbar * np.pi * RADIUS**2 * cn_alpha
        mu_a = n_alpha * (x_cp - cg_x) / i_lat
        mu_c = THRUST * (cg_x + ENGINE["gimbal"]) / i_lat
        wc, zeta = 2.0, 0.7  # rigid-body PD placement (domain.md §7)
        kp.append((wc**2 + mu_a) / mu_c)
        kd.append(2 * zeta * wc / mu_c)
        slices.append(
            {
                "t": t,
                "label": label,
                "mach": mach,
                "qbar": qbar,
                "velocity": velocity,
                "drag": drag,
                "thrust": {"main": THRUST},
                "mass": {"mass": mass, "cg": [cg_x, 0.0, 0.0], "inertia": inertia.tolist()},
                "aero": {"cn_alpha": cn_alpha, "ref_area": np.pi * RADIUS**2, "x_cp": x_cp},
                "slosh": {
                    "prop": {"mass": m_s, "x": -s_slosh, "omega": float(omega), "damping": 0.005}
                },
                "modes": {"file": f"{mode_dir.name}/{path.name}", "format": "stations"},
            }
        )
    doc = {
        "schema_version": 1,
        "metadata": {
            "name": "quickstart",
            "description": "Small single-stage vehicle for the quick start",
        },
        "units": {"system": "SI"},
        "frame": {"x": "forward"},
        "fem": {"includes_slosh": False, "includes_engines": False, "default_damping": 0.005},
        "stations": {n: {"x": -s} for n, s in stations.items()},
        "engines": [
            {
                "name": "main",
                "station": "gimbal",
                "mass": ENGINE["mass"],
                "cg_offset": ENGINE["cg_offset"],
                "inertia_gimbal": ENGINE["inertia_gimbal"],
            }
        ],
        "tanks": [{"name": "prop", "station": "tank", "model": "spring", "propellant": "LOX/RP-1"}],
        "sensors": [
            {"name": "imu", "kind": "attitude", "station": "imu"},
            {"name": "gyro", "kind": "rate_gyro", "station": "gyro"},
        ],
        "actuator": {"model": "second_order", "bandwidth": 70.0, "damping": 0.6},
        "controller": {
            "attitude_sensor": "imu",
            "rate_blend": {"gyro": 1.0},
            "delay": 0.01,
            "pitch": {"kp": kp[1], "kd": kd[1]},
            "yaw": {"kp": kp[1], "kd": kd[1]},
            "filters": [{"kind": "lowpass2", "path": "command", "omega": 40.0, "zeta": 0.7}],
            "schedule": {
                "times": [s[1] for s in SLICES],
                "pitch": {"kp": kp, "kd": kd},
                "yaw": {"kp": kp, "kd": kd},
            },
        },
        "criteria": {
            # the attitude loop must be fast enough for wind and tower clearance from lift-off
            "min_crossover": [
                {"start": 0.0, "end": 10.0, "omega": 1.0, "label": "lift-off and tower clearance"},
                {"start": 10.0, "end": 65.0, "omega": 1.5, "label": "atmospheric ascent"},
            ],
        },
        "slices": slices,
    }
    out.write_text(
        "# Generated by vehicles/make_quickstart.py — edit the script, not this file.\n"
        + tomli_w.dumps(doc)
    )
    return out


# The design a GN&C engineer would fly, by rocketlin's own tools; the same as the command
#   rocketlin design vehicles/quickstart.toml --method pd --objective margin --notch bend1 \
#       --notch bend2 --midpoints 3 --robust --robust-pool 40 -o vehicles/quickstart.toml
# (the design ignores the file's own controller, so re-running it on the committed file
# regenerates the committed controller).
DESIGN = {"method": "pd", "objective": "margin", "notches": ("bend1", "bend2"), "per_interval": 3}
ROBUST_POOL = 40  # dispersed design cases per slice (seed: the specification's + 7919)


def build_designed(out: Path) -> Path:
    """:func:`build`, then replace the preliminary controller by ``rocketlin design``'s schedule
    and filters, designed robustly over the dispersions of ``quickstart.dispersions.toml``
    (so the quick start shows a vehicle that meets its nominal criteria everywhere and its
    dispersed criteria in a fresh Monte Carlo set)."""
    from rocketlin.design import DesignOptions, design_vehicle, write_design
    from rocketlin.dispersions import design_cases, load_dispersion_spec
    from rocketlin.vehicle import load_vehicle

    build(out)
    vehicle = load_vehicle(out)
    spec = load_dispersion_spec(Path(out).with_name("quickstart.dispersions.toml"))
    dispersed = design_cases(vehicle, spec, cases=ROBUST_POOL)
    design = design_vehicle(vehicle, options=DesignOptions(**DESIGN), dispersed=dispersed)
    if not design.passed:
        raise RuntimeError(
            f"the quick-start design does not meet its criteria:\n{design.summary()}"
        )
    how = " ".join(f"--notch {m}" for m in DESIGN["notches"])
    return write_design(
        out,
        design.vehicle,
        out,
        note=f"controller designed by rocketlin design --method {DESIGN['method']} --objective"
        f" {DESIGN['objective']} {how} --midpoints {DESIGN['per_interval']} --robust"
        f" --robust-pool {ROBUST_POOL} --robust-cases 8",  # the CLI's note, word for word
    )


if __name__ == "__main__":
    print(build_designed(Path(__file__).with_name("quickstart.toml")))
