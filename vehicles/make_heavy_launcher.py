"""Generate ``vehicles/heavy_launcher.toml``: a two-stage Saturn IB-class launcher.

Everything comes from one mass and stiffness distribution, so mass, c.g., inertia and bending
modes are mutually consistent:

- **Layout** (distance aft of the nose, m): launch escape tower 0–10, command/service module
  10–21, adapter 21–29, instrument unit 29–30 (IMU, forward rate gyro), upper stage 30–48 (LH2
  tank forward, LOX tank aft, one gimballed engine; aft rate gyro at its aft skirt), interstage
  48–51, first stage 51–68 (clustered LOX and kerosene tanks, 4 fixed inboard and 4 gimballed
  outboard engines). Figures are rounded public Saturn IB numbers (``shared/data``), made
  consistent rather than copied.
- **Trajectory**: a pitch program (flight-path angle against time, zero angle of attack)
  after a 10 s vertical rise, integrated with thrust rising from
  sea level to vacuum with ambient pressure, drag from a Mach-dependent C_D and an exponential
  atmosphere. Events (transonic, max q̄, max μ_α) are found on the trajectory.
- **Propellant** depletes linearly with burn time; each cylindrical tank's sloshing mass, its
  station and first-mode frequency follow the flat-bottom cylinder model (Abramson, NASA SP-106,
  ch. 6; Dodge, SwRI 2000 update): with ξ₁ = 1.8412, radius R, liquid height h,
  m_s/m_liq = 2R·tanh(ξ₁h/R)/(ξ₁(ξ₁²−1)h), ω_s² = a_x·(ξ₁/R)·tanh(ξ₁h/R), slosh mass
  h/2 − (2R/ξ₁)·tanh(ξ₁h/(2R)) forward of the liquid c.g. Clustered tanks slosh in phase and are
  lumped into one equivalent tank per propellant on the axis.
- **Structure**: a free-free Euler–Bernoulli beam (``rocketlin.structures``) of the *reduced*
  body — sloshing masses and gimballed engine masses removed; the non-sloshing propellant,
  structure and fixed engines included — solved at each slice; 8 bending modes per plane.
  Bending stiffness E·π·R³·t of equivalent aluminium shells.
- **Whole-vehicle mass properties** add the slosh masses and the gimballed engines (at their
  lateral positions) to the beam's, with the parallel-axis theorem.

The file is written in in-slinch-s with x aft (the z axis flips), as a structures group would
deliver it: first-stage slices' modes as NASTRAN punch files, upper-stage slices' as node
eigenvector files (with non-unit generalised masses, renormalised on load). ``build(units=...,
frame=...)`` writes the same vehicle in any unit system and frame (the test suite writes it in SI
too and compares).

:func:`build` gives the vehicle a preliminary PD schedule by rigid-body placement (the controller
kept in ``heavy_launcher_preliminary.toml`` for the before/after story); :func:`build_designed`
then replaces it by the controller ``rocketlin design`` produces (gain schedule, low-pass and
notches scheduled on the tracked bending frequencies), checked by the margins engine against the
vehicle's criteria — with its minimum rigid crossover per flight phase — at every slice and
design mid-point. Run: ``python vehicles/make_heavy_launcher.py`` (the design takes a few minutes on
one core; ``--preliminary`` writes the vehicle with the preliminary controller only).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import tomli_w
from scipy.integrate import solve_ivp

from rocketlin.frames import Frame
from rocketlin.structures import BeamModel, PointMass, free_free_modes, mass_properties
from rocketlin.units import DIMENSIONS, unit_system
from rocketlin.vehicle.modefiles import write_node_modes, write_punch_modes

G0 = 9.80665
XI1 = 1.8412  # first root of J1'
E_AL = 70e9  # Pa
DX = 0.5  # node spacing, m
N_MODES_PER_PLANE = 8
DAMPING = 0.005

# --------------------------------------------------------------------------- configuration
LENGTH_FULL = 68.0
LENGTH_UPPER = 48.0  # after first-stage separation (nose to upper-stage aft end)
REF_AREA = np.pi * 3.3**2

# (start, end, mass per length kg/m, radius m, wall thickness m) of the dry structure
SECTIONS_UPPER = [
    (0.0, 10.0, 60.0, 0.6, 0.004),  # escape tower (lattice)
    (10.0, 21.0, 1700.0, 1.95, 0.006),  # CSM
    (21.0, 29.0, 450.0, 3.0, 0.005),  # adapter
    (29.0, 30.0, 2000.0, 3.3, 0.006),  # instrument unit
    (30.0, 48.0, 560.0, 3.3, 0.006),  # upper stage dry
]
SECTIONS_LOWER = [
    (48.0, 51.0, 1000.0, 3.3, 0.006),  # interstage
    (51.0, 68.0, 2100.0, 3.3, 0.011),  # first stage, clustered tanks and thrust structure
]
LUMPS_UPPER = [("escape_motor", 4.0, 3000.0)]  # (name, station aft of nose m, mass kg)
LUMPS_LOWER = [("inboard_engines", 66.5, 4 * 1000.0)]

# propellant tanks: name, stage, propellant, top station, bottom station, radius, count, full mass
TANKS = [
    ("lh2", 2, "LH2", 31.0, 40.0, 3.2, 1, 17_000.0),
    ("lox2", 2, "LOX", 41.0, 46.5, 3.2, 1, 88_000.0),
    ("fuel1", 1, "RP-1", 52.5, 63.5, 1.33, 4, 125_000.0),
    ("lox1", 1, "LOX", 52.5, 63.5, 1.33, 5, 275_000.0),
]

# engines: name, stage, gimbal station aft of nose, y, z (m), moving mass, l_e, I_eg, sea-level / vacuum thrust N
_R_OUT = 1.9
ENGINES = [
    *(
        (
            f"h1_{k + 1}",
            1,
            65.5,
            _R_OUT * np.cos(a),
            _R_OUT * np.sin(a),
            700.0,
            0.8,
            750.0,
            0.89e6,
            1.0e6,
        )
        for k, a in enumerate(np.deg2rad([45.0, 135.0, 225.0, 315.0]))
    ),
    ("j2", 2, 47.5, 0.0, 0.0, 1400.0, 1.0, 2100.0, 1.0e6, 1.0e6),
]
FIXED_THRUST_SL, FIXED_THRUST_VAC = 4 * 0.89e6, 4 * 1.0e6  # four inboard fixed engines
BURN1, BURN2, STAGING, IGNITION2 = 145.0, 470.0, 147.0, 150.0
# slosh damping (fraction of critical): bare first-stage cluster tanks 0.3 %, baffled upper-stage
# tanks 0.5 % (Abramson, NASA SP-106, ch. 4: ring baffles give 0.5–2 %)
SLOSH_DAMPING = {"fuel1": 0.003, "lox1": 0.003, "lh2": 0.005, "lox2": 0.005}
SENSORS = [
    ("imu", "attitude", 29.5),
    ("gyro_fwd", "rate_gyro", 29.0),
    ("gyro_aft", "rate_gyro", 47.0),
    ("accel", "accelerometer", 30.0),
]


@dataclass(frozen=True)
class TrajectoryPoint:
    """Flight condition at time t (SI)."""

    t: float
    velocity: float
    altitude: float
    mach: float
    qbar: float
    drag: float
    thrust_per_engine: dict
    stage: int


# --------------------------------------------------------------------------- atmosphere and aero
KARMAN = 100e3  # m: above it the atmosphere is taken as vacuum (q̄, drag and aero exactly 0)


def _atmosphere(h: float) -> tuple[float, float, float]:
    """Density kg/m³, pressure Pa, speed of sound m/s (exponential fit, isothermal above 11 km,
    vacuum above 100 km so upper-stage slices carry no vanishing-but-nonzero aero coupling)."""
    if h > KARMAN:
        return 0.0, 0.0, 295.0
    rho = 1.225 * np.exp(-h / 8500.0)
    p = 101325.0 * np.exp(-h / 7400.0)
    a = 340.3 - 0.0041 * min(h, 11000.0)
    return rho, p, a


def drag_coefficient(mach: float) -> float:
    """Axial-force coefficient of a slender launcher: 0.30 subsonic, 0.55 transonic peak, 0.25 high."""
    return (
        0.30
        + 0.25 * np.exp(-(((mach - 1.1) / 0.35) ** 2))
        - 0.05 * np.clip((mach - 1.5) / 2.0, 0.0, 1.0)
    )


def normal_force_slope(mach: float) -> float:
    """C_Nα per rad (escape tower and capsule included): 3.2 subsonic, 4.2 peak near M 1.2."""
    return (
        3.2
        + 1.0 * np.exp(-(((mach - 1.2) / 0.5) ** 2))
        - 0.6 * np.clip((mach - 1.5) / 3.0, 0.0, 1.0)
    )


def centre_of_pressure(mach: float) -> float:
    """c.p. station aft of the nose, m: fins move it aft, the tower and capsule flare forward."""
    return 37.0 - 4.0 * np.exp(-(((mach - 1.2) / 0.6) ** 2))


def _thrust(stage: int, p_amb: float) -> tuple[dict, float]:
    frac = p_amb / 101325.0
    out = {}
    for name, st, *_rest, t_sl, t_vac in ENGINES:
        if st == stage:
            out[name] = t_vac - (t_vac - t_sl) * frac
    fixed = (FIXED_THRUST_VAC - (FIXED_THRUST_VAC - FIXED_THRUST_SL) * frac) if stage == 1 else 0.0
    return out, fixed


def _mass_flow(stage: int) -> float:
    tank_mass = sum(t[7] for t in TANKS if t[1] == stage)
    return tank_mass / (BURN1 if stage == 1 else BURN2)


def propellant_fraction(tank_stage: int, t: float) -> float:
    """Fraction of the loaded propellant remaining in a stage's tanks at time t."""
    if tank_stage == 1:
        return float(np.clip(1.0 - t / BURN1, 0.0, 1.0))
    return float(np.clip(1.0 - max(t - IGNITION2, 0.0) / BURN2, 0.0, 1.0))


def total_mass(t: float) -> float:
    """Whole-vehicle mass at time t, kg (dry + remaining propellant)."""
    return sum(_component_masses(t).values())


def _component_masses(t: float) -> dict:
    stage = 1 if t < STAGING else 2
    m = {}
    for sections in (SECTIONS_UPPER, SECTIONS_LOWER if stage == 1 else []):
        for a, b, mpl, *_ in sections:
            m[f"dry{a}"] = mpl * (b - a)
    for name, _x, mass in LUMPS_UPPER + (LUMPS_LOWER if stage == 1 else []):
        m[name] = mass
    for name, st, *_rest in ENGINES:
        if st == 2 or stage == 1:
            m[name] = _rest[3]
    for name, st, *_r, full in TANKS:
        if st == 2 or stage == 1:
            m[name] = full * propellant_fraction(st, t)
    return m


# --------------------------------------------------------------------------- trajectory
def flight_path_angle(t: float) -> float:
    """Pitch program, rad: vertical for 10 s, then down to 25° at first-stage burnout, 2° at 470 s."""
    if t < 10.0:
        return np.pi / 2
    if t < BURN1:
        return np.deg2rad(90.0 - 65.0 * ((t - 10.0) / (BURN1 - 10.0)) ** 0.8)
    return np.deg2rad(25.0 - 23.0 * min((t - BURN1) / (470.0 - BURN1), 1.0))


def trajectory(t_end: float = 480.0) -> callable:
    """Integrate the ascent; returns a function t → TrajectoryPoint."""

    def rhs(t, y):
        v, h = y
        gamma = flight_path_angle(t)
        stage = 1 if t < STAGING else 2
        burning = t < BURN1 or (IGNITION2 <= t < IGNITION2 + BURN2)
        rho, p, a = _atmosphere(h)
        thrusts, fixed = _thrust(stage, p)
        f = (sum(thrusts.values()) + fixed) if burning else 0.0
        drag = 0.5 * rho * v**2 * REF_AREA * drag_coefficient(v / a)
        vdot = (f - drag) / total_mass(t) - G0 * np.sin(gamma)
        return [vdot, v * np.sin(gamma)]

    sol = solve_ivp(rhs, (0.0, t_end), [0.1, 0.0], max_step=0.5, dense_output=True, rtol=1e-8)

    def at(t: float) -> TrajectoryPoint:
        v, h = sol.sol(t)
        stage = 1 if t < STAGING else 2
        rho, p, a = _atmosphere(h)
        thrusts, fixed = _thrust(stage, p)
        mach = v / a
        qbar = 0.5 * rho * v**2
        if stage == 1:
            # the four inboard engines are fixed: their thrust is split over engines "h1_fixed"
            thrusts = {**thrusts, "h1_fixed": fixed}
        return TrajectoryPoint(
            t=t,
            velocity=float(v),
            altitude=float(h),
            mach=float(mach),
            qbar=float(qbar),
            drag=float(qbar * REF_AREA * drag_coefficient(mach)),
            thrust_per_engine=thrusts,
            stage=stage,
        )

    return at


# --------------------------------------------------------------------------- slosh
def slosh_state(tank: tuple, t: float, a_x: float) -> dict | None:
    """Equivalent slosh of a (cluster of) cylindrical tank(s) at time t; SI, stations aft of nose."""
    name, stage, _prop, top, bottom, radius, count, full = tank
    frac = propellant_fraction(stage, t)
    if frac <= 0.02:
        return None
    m_liq = full * frac / count
    height_full = bottom - top
    h = height_full * frac
    ratio = XI1 * h / radius
    m_s = m_liq * 2.0 * radius * np.tanh(ratio) / (XI1 * (XI1**2 - 1.0) * h)
    omega = np.sqrt(a_x * XI1 / radius * np.tanh(ratio))
    cg_liquid = bottom - h / 2.0
    above = h / 2.0 - 2.0 * radius / XI1 * np.tanh(XI1 * h / (2.0 * radius))
    return {
        "mass": count * m_s,
        "fixed_mass": count * (m_liq - m_s),
        "station": cg_liquid - above,
        "liquid": (bottom - h, bottom),
        "omega": float(omega),
    }


# --------------------------------------------------------------------------- the beam at a slice
def beam_at(t: float, a_x: float) -> tuple[BeamModel, dict]:
    """Reduced-body beam (no slosh masses, no gimballed engines) and the slosh states at t."""
    stage = 1 if t < STAGING else 2
    length = LENGTH_FULL if stage == 1 else LENGTH_UPPER
    s_nodes = np.round(np.arange(0.0, length + DX / 2, DX), 6)
    mid = 0.5 * (s_nodes[1:] + s_nodes[:-1])
    mpl = np.zeros(mid.size)
    ei = np.zeros(mid.size)
    roll = np.zeros(mid.size)
    sections = SECTIONS_UPPER + (SECTIONS_LOWER if stage == 1 else [])
    for a, b, m_per_len, radius, wall in sections:
        sel = (mid >= a) & (mid < b)
        mpl[sel] += m_per_len
        ei[sel] = E_AL * np.pi * radius**3 * wall
        roll[sel] += m_per_len * radius**2
    slosh = {}
    for tank in TANKS:
        if tank[1] == 2 or stage == 1:
            st = slosh_state(tank, t, a_x)
            if st is None:
                continue
            slosh[tank[0]] = st
            lo, hi = st["liquid"]
            sel = (mid >= lo) & (mid < hi)
            if np.any(sel):
                mpl[sel] += st["fixed_mass"] / (DX * np.count_nonzero(sel))
                roll[sel] += st["fixed_mass"] / (DX * np.count_nonzero(sel)) * tank[5] ** 2 / 2.0
    lumps = [
        PointMass(x=-s, mass=m, name=n)
        for n, s, m in LUMPS_UPPER + (LUMPS_LOWER if stage == 1 else [])
    ]
    if stage == 1:  # the upper-stage engine is locked structure until it ignites
        _n, _st, s_g, _y, _z, m_e, l_e, *_ = ENGINES[-1]
        lumps.append(PointMass(x=-(s_g + DX * round(l_e / DX)), mass=m_e, name="j2 (locked)"))
    beam = BeamModel(
        x=-s_nodes,
        mass_per_length=mpl,
        ei_y=ei,
        point_masses=tuple(lumps),
        roll_inertia_per_length=roll,
        name=f"heavy launcher t={t:g}s",
    )
    return beam, slosh


def whole_vehicle(
    beam: BeamModel, slosh: dict, engines: list[tuple]
) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass kg, c.g. (3,) m and inertia (3,3) kg·m² (body frame) of beam + slosh + moving engines."""
    mp = mass_properties(beam)
    points = [(st["mass"], np.array([-st["station"], 0.0, 0.0])) for st in slosh.values()]
    for _n, _st, s_g, y, z, m_e, l_e, _i, *_ in engines:
        points.append((m_e, np.array([-(s_g + l_e), y, z])))
    mass = mp.mass + sum(m for m, _ in points)
    cg = (mp.mass * mp.cg + sum(m * p for m, p in points)) / mass
    inertia = np.array(mp.inertia) + mp.mass * _parallel(mp.cg - cg)
    for m, p in points:
        inertia += m * _parallel(p - cg)
    # engines' own inertia about their c.g. (pitch/yaw): I_eg − m_e·l_e²; roll: neglected
    for _n, _st, _s, _y, _z, m_e, l_e, i_eg, *_ in engines:
        inertia += np.diag([0.0, i_eg - m_e * l_e**2, i_eg - m_e * l_e**2])
    return float(mass), cg, inertia


def _parallel(r: np.ndarray) -> np.ndarray:
    return float(r @ r) * np.eye(3) - np.outer(r, r)


# --------------------------------------------------------------------------- slices
def choose_slice_times(traj) -> list[tuple[str, float]]:
    """Liftoff, transonic, max q̄, max μ_α, pre-staging, upper-stage ignition and late burn."""
    ts = np.arange(1.0, 140.0, 0.5)
    pts = [traj(t) for t in ts]
    machs = np.array([p.mach for p in pts])
    qbars = np.array([p.qbar for p in pts])
    t_transonic = float(ts[np.argmin(np.abs(machs - 1.0))])
    t_maxq = float(ts[np.argmax(qbars)])
    mu = []
    for p in pts:
        mass_t = total_mass(p.t)
        a_x = (sum(p.thrust_per_engine.values()) - p.drag) / mass_t
        beam, slosh = beam_at(p.t, a_x)
        _m, cg, inertia = whole_vehicle(beam, slosh, [e for e in ENGINES if e[1] == 1])
        l_alpha = (-centre_of_pressure(p.mach)) - cg[0]
        mu.append(p.qbar * REF_AREA * normal_force_slope(p.mach) * l_alpha / inertia[1, 1])
    t_maxmu = float(ts[int(np.argmax(mu))])
    times = [("liftoff", 2.0), ("transonic", t_transonic), ("max-q", t_maxq)]
    if abs(t_maxmu - t_maxq) >= 2.0 and abs(t_maxmu - t_transonic) >= 2.0:
        times.append(("max-mu-alpha", t_maxmu))
    times += [("pre-staging", 140.0), ("stage2-ignition", 155.0), ("stage2-late", 450.0)]
    return sorted(times, key=lambda item: item[1])


def build(
    out: Path,
    *,
    units: str = "in-slinch-s",
    frame: Frame | None = None,
    mode_formats: str = "native",
) -> Path:
    """Write the vehicle file ``out`` and its mode files in ``units`` and ``frame``.

    ``mode_formats = "native"`` writes punch files for stage-1 slices and node files for stage-2;
    the physical content is independent of ``units``, ``frame`` and the formats.
    """
    frame = frame or Frame(x="aft", flip="z")
    us = unit_system(units)
    sign = frame.rotation[0, 0]
    L = us.factor(DIMENSIONS["length"])

    def c(value, dim):
        return value / us.factor(DIMENSIONS[dim])

    def pos_body(p_body):
        return [float(v) / L for v in frame.from_body(np.asarray(p_body, float))]

    traj = trajectory()
    slices = choose_slice_times(traj)
    out = Path(out)
    mode_dir = out.parent / f"{out.stem}_modes"
    mode_dir.mkdir(parents=True, exist_ok=True)

    stations = {"nose": 0.0}
    for name, _kind, s in SENSORS:
        stations[name] = s
    for tank in TANKS:
        stations[f"{tank[0]}_tank"] = DX * round(0.5 * (tank[3] + tank[4]) / DX)
    station_pos = {n: np.array([-s, 0.0, 0.0]) for n, s in stations.items()}
    for name, _st, s_g, y, z, *_ in ENGINES:
        station_pos[f"gimbal_{name}"] = np.array([-s_g, y, z])
    station_pos["gimbal_h1_fixed"] = np.array([-65.5, 0.0, 0.0])

    doc = {
        "schema_version": 1,
        "metadata": {
            "name": "heavy_launcher",
            "description": "Two-stage Saturn IB-class launcher generated by vehicles/make_heavy_launcher.py",
        },
        "units": {"system": units},
        "frame": {"x": frame.x, **({"flip": frame.flip} if frame.flip else {})},
        "fem": {"includes_slosh": False, "includes_engines": False, "default_damping": DAMPING},
        "stations": {},
    }
    for name, p in station_pos.items():
        x, y, z = pos_body(p)
        doc["stations"][name] = {
            "x": x,
            **({"y": y} if abs(y) > 0 else {}),
            **({"z": z} if abs(z) > 0 else {}),
        }
    doc["engines"] = [
        {
            "name": name,
            "station": f"gimbal_{name}",
            "mass": c(m_e, "mass"),
            "cg_offset": c(l_e, "length"),
            "inertia_gimbal": c(i_eg, "inertia"),
            "gimballed": True,
            "max_deflection": float(np.deg2rad(8.0)),
        }
        for name, _st, _s, _y, _z, m_e, l_e, i_eg, *_ in ENGINES
    ]
    # the four fixed inboard engines: one equivalent non-gimballed engine on the axis (their mass is in the beam)
    doc["engines"].append(
        {
            "name": "h1_fixed",
            "station": "gimbal_h1_fixed",
            "mass": c(4 * 700.0, "mass"),
            "cg_offset": c(0.8, "length"),
            "inertia_gimbal": c(4 * 750.0, "inertia"),
            "gimballed": False,
        }
    )
    doc["tanks"] = [
        {"name": t[0], "station": f"{t[0]}_tank", "model": "spring", "propellant": t[2]}
        for t in TANKS
    ]
    doc["sensors"] = [
        {
            "name": n,
            "kind": k,
            "station": n,
            **({"bandwidth": 150.0} if k != "accelerometer" else {}),
        }
        for n, k, _s in SENSORS
    ]
    doc["actuator"] = {
        "model": "second_order",
        "bandwidth": 2 * np.pi * 12.0,
        "damping": 0.6,
        "rate_limit": 0.35,
        "position_limit": float(np.deg2rad(8.0)),
    }
    slice_tables = []
    sched_t, sched_kp, sched_kd = [], [], []
    for label, t in slices:
        p = traj(t)
        engines_now = [e for e in ENGINES if e[1] == p.stage]
        mass_t = total_mass(t)
        a_x = (sum(p.thrust_per_engine.values()) - p.drag) / mass_t
        beam, slosh = beam_at(t, a_x)
        m_total, cg, inertia = whole_vehicle(beam, slosh, engines_now)
        if abs(m_total - mass_t) > 1e-6 * mass_t:
            raise RuntimeError(f"mass bookkeeping mismatch at t={t}: {m_total} vs {mass_t}")
        modes = free_free_modes(beam, n_modes_per_plane=N_MODES_PER_PLANE)
        node_ids = 1000 + np.arange(beam.n_nodes)
        # stations → nearest node (stations sit on the 0.5 m grid)
        used = [f"gimbal_{e[0]}" for e in engines_now] + [n for n, _k, _s in SENSORS]
        if p.stage == 1:
            used.append("gimbal_h1_fixed")
        used += [f"{name}_tank" for name in slosh]
        station_nodes = {}
        for name in used:
            i = int(np.argmin(np.abs(beam.x - station_pos[name][0])))
            if abs(beam.x[i] - station_pos[name][0]) > 1e-6:
                raise RuntimeError(f"station {name} is not on a beam node")
            station_nodes[name] = int(node_ids[i])
        modes_table = {"station_nodes": station_nodes, "damping": DAMPING}
        stem = f"t{int(round(t)):03d}"
        if mode_formats == "native" and p.stage == 1:
            path = mode_dir / f"{stem}.pch"
            write_punch_modes(
                path,
                node_ids,
                modes.shapes,
                modes.frequencies,
                units=us,
                frame=frame,
                title=f"heavy launcher reduced-body beam FEM, t = {t:g} s",
                digits=10,
            )
            modes_table.update(
                {
                    "file": f"{mode_dir.name}/{path.name}",
                    "format": "punch",
                    "generalised_mass": 1.0,
                    "labels": list(modes.labels),
                }
            )
        else:
            path = mode_dir / f"{stem}.npz"
            gen_mass = np.full(modes.count, 2.5)  # shapes scaled by √2.5: renormalised on load
            write_node_modes(
                path,
                node_ids,
                modes.shapes,
                modes.frequencies,
                units=us,
                frame=frame,
                generalised_mass=gen_mass,
                labels=modes.labels,
            )
            modes_table.update(
                {"file": f"{mode_dir.name}/{path.name}", "format": "nodes", "renormalise": True}
            )
        thrust = {n: c(f, "force") for n, f in p.thrust_per_engine.items()}
        aero = {
            "cn_alpha": float(normal_force_slope(p.mach)),
            "ref_area": c(REF_AREA, "area"),
            "x_cp": c(sign * (-centre_of_pressure(p.mach)), "length"),
        }
        slosh_tab = {
            name: {
                "mass": c(st["mass"], "mass"),
                "x": c(sign * (-st["station"]), "length"),
                "omega": st["omega"],
                "damping": SLOSH_DAMPING[name],
            }
            for name, st in slosh.items()
        }
        slice_tables.append(
            {
                "t": float(t),
                "label": label,
                "mach": p.mach,
                "qbar": c(p.qbar, "pressure"),
                "velocity": c(p.velocity, "velocity"),
                "drag": c(p.drag, "force"),
                "thrust": thrust,
                "mass": {
                    "mass": c(m_total, "mass"),
                    "cg": pos_body(cg),
                    "inertia": (
                        frame.tensor_from_body(inertia) / us.factor(DIMENSIONS["inertia"])
                    ).tolist(),
                },
                "aero": aero,
                "slosh": slosh_tab,
                "modes": modes_table,
            }
        )
        # preliminary PD schedule by rigid-body placement (domain.md §7): ω_c = 1.5 rad/s, ζ = 0.7
        gimballed = [(e, p.thrust_per_engine[e[0]]) for e in engines_now]
        mu_c = sum(f * (cg[0] + e[2]) for e, f in gimballed) / inertia[1, 1]
        mu_a = (
            p.qbar
            * REF_AREA
            * normal_force_slope(p.mach)
            * (-centre_of_pressure(p.mach) - cg[0])
            / inertia[1, 1]
        )
        wc, zeta = 1.5, 0.7
        sched_t.append(float(t))
        sched_kp.append(float((wc**2 + mu_a) / mu_c))
        sched_kd.append(float(2 * zeta * wc / mu_c))
    doc["controller"] = {
        "attitude_sensor": "imu",
        "rate_blend": {"gyro_fwd": 0.5, "gyro_aft": 0.5},
        "accelerometer": "accel",
        "delay": 0.02,
        "sample_rate": 50.0,
        "pitch": {"kp": sched_kp[0], "kd": sched_kd[0]},
        "yaw": {"kp": sched_kp[0], "kd": sched_kd[0]},
        "roll": {"kp": 1.0, "kd": 0.3},
        "filters": [
            {"kind": "lowpass2", "path": "command", "name": "bending", "omega": 25.0, "zeta": 0.7}
        ],
        "schedule": {
            "times": sched_t,
            "interpolation": "linear",
            "pitch": {"kp": sched_kp, "kd": sched_kd},
            "yaw": {"kp": sched_kp, "kd": sched_kd},
        },
    }
    # the attitude loop must answer the wind from lift-off through the first-stage ascent; the
    # second stage (vacuum, no aerodynamic torque) only needs to hold attitude and steer
    doc["criteria"] = {
        "min_crossover": [
            {"start": 0.0, "end": 150.0, "omega": 0.8, "label": "first-stage ascent"},
            {"start": 150.0, "end": 480.0, "omega": 0.5, "label": "second stage"},
        ],
    }
    doc["slices"] = slice_tables
    out.write_text(
        "# Generated by vehicles/make_heavy_launcher.py — edit the script, not this file.\n"
        + tomli_w.dumps(doc),
        encoding="utf-8",
    )
    return out


# The design the example carries, by rocketlin's own tools; the same as the command
#   rocketlin design vehicles/heavy_launcher.toml --method pd --objective margin \
#       --notch bend1 --notch bend2 --midpoints 1 -o vehicles/heavy_launcher.toml
# (the design ignores the file's own gains and filters, so re-running it on the committed file
# regenerates the committed controller).
DESIGN = {"method": "pd", "objective": "margin", "notches": ("bend1", "bend2"), "per_interval": 1}


def build_designed(out: Path, *, units: str = "in-slinch-s") -> Path:
    """:func:`build`, then replace the preliminary controller by ``rocketlin design``'s schedule
    and filters (``DESIGN``), so the example shows a vehicle that meets its nominal criteria and
    its minimum crossover at every slice and design mid-point (one per interval; the report's
    whole-flight grid still finds failures between them, vehicles/README.md)."""
    from rocketlin.design import DesignOptions, design_vehicle, write_design
    from rocketlin.vehicle import load_vehicle

    build(out, units=units)
    design = design_vehicle(load_vehicle(out), options=DesignOptions(**DESIGN))
    if not design.passed:
        raise RuntimeError(
            f"the heavy-launcher design does not meet its criteria:\n{design.summary()}"
        )
    how = " ".join(f"--notch {m}" for m in DESIGN["notches"])
    return write_design(
        out,
        design.vehicle,
        out,
        note=f"controller designed by rocketlin design --method {DESIGN['method']} --objective"
        f" {DESIGN['objective']} {how} --midpoints {DESIGN['per_interval']}",  # the CLI's note
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(Path(__file__).with_name("heavy_launcher.toml")))
    parser.add_argument("--units", default="in-slinch-s")
    parser.add_argument("--preliminary", action="store_true",
                        help="keep the preliminary rigid-body PD schedule (no design)")  # fmt: skip
    args = parser.parse_args()
    make = build if args.preliminary else build_designed
    print(make(Path(args.out), units=args.units))


if __name__ == "__main__":
    main()
