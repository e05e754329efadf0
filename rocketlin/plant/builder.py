"""The generalised-coordinate plant builder: one path for the eight formulations.

:func:`build_plant` assembles, for a :class:`~rocketlin.vehicle.model.TimeSlice` of a
:class:`~rocketlin.vehicle.model.Vehicle`,

    M q̈ + C q̇ + K q = B u

as a sum of contributions over all coordinates q (:mod:`rocketlin.plant.layout`):

=====================  ===========================================  ==========================
contribution           terms                                        module
=====================  ===========================================  ==========================
rigid + elastic body   rigid mass properties of the FEM body, unit   :mod:`.bodies`
                       modal masses, ω_i², 2ζ_iω_i
attached bodies        slosh masses (spring or pendulum) and          :mod:`.bodies`
                       engines: kinetic energy (true − locked in the
                       integrated body), springs and dampers
pseudo-gravity         ``−m a_x X̂`` on every mass                    :mod:`.bodies`
thrust                 follower thrust of every engine               :mod:`.forces`
drag, aerodynamics     axial force, N_α α at the c.p., wind input    :mod:`.forces`
=====================  ===========================================  ==========================

(derivations in those modules). The formulation switches change only *data* of the same
assembly: which attached bodies the FEM contains (integrated / reduced body, from the mode data's
:class:`~rocketlin.vehicle.model.FEMBody`), whether the attached body of a slosh tank slides
(spring) or swings (pendulum), and whether the engine coordinates are free (``'torque'``: the
actuator torque is the generalised force on the nozzle angle, input ``tvc.{…}.torque``) or
prescribed (``'prescribed'``: their columns move to the right-hand side,
``B_δ = −K_fp``, ``B_δ̇ = −C_fp``, ``B_δ̈ = −M_fp``, inputs ``tvc.{…}.delta``, ``_dot``, ``_ddot``).
The first-order model is formed by :class:`~rocketlin.plant.model.PlantModel` (Cholesky of M).

Sign convention (docs/theory/conventions.md): pitch-plane translation ``z_p = −t_z`` and θ about +y, so a
point at station x moves by ``z_p + x θ``; planar mode displacement ``φ_p = −t_z`` and slope
``σ_p = r_y = dφ_p/dx``. Yaw: ``y = t_y``, ψ about +z, ``σ = r_z = dφ_y/dx``; yaw mirrors pitch
(``δ_y > 0`` gives the moment ``+T l δ_y`` about z and the force ``−T δ_y`` along y).
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from ..vehicle.model import TimeSlice, Vehicle
from .bodies import attached_bodies, axial_stiffness, body_part, elastic_terms, inertia_matrix
from .forces import aero_terms, drag_stiffness, thrust_stiffness
from .layout import make_layout
from .model import PlantModel
from .options import PlantOptions
from .sensors import plant_outputs

__all__ = ["build_plant", "build_plants"]


def build_plant(
    vehicle: Vehicle, time_slice: TimeSlice, *, options: PlantOptions | None = None
) -> PlantModel:
    """Build the linear plant of ``vehicle`` at ``time_slice``.

    Parameters
    ----------
    vehicle : Vehicle
        Configuration (engines, tanks, sensors, stations, controller rate blend and mixing,
        ``fem_body``), SI units, body frame.
    time_slice : TimeSlice
        Mass properties of the whole vehicle, thrust, drag, aerodynamics, slosh states and modes.
    options : PlantOptions, optional
        Plane, formulation and terms; defaults to ``PlantOptions()`` (planar pitch, prescribed
        engine motion, declared slosh models, all modes).

    Returns
    -------
    PlantModel
        Generalised-coordinate matrices and the named state space ``plant.system``.

    Raises
    ------
    rocketlin.errors.ModelError
        Inconsistent data (masses, pendulum lengths, unknown engines, rate-blend weights).
    rocketlin.errors.MassMatrixError
        The generalised mass matrix is not positive definite (unless ``mass_matrix_check='warn'``).
    """
    options = PlantOptions() if options is None else options
    ts = time_slice
    if options.plane == "three_axis" and ts.mass.planar:
        raise ModelError(
            f"{vehicle.source}: slice {ts.name!r} gives planar mass properties only "
            "(inertia_pitch / inertia_yaw, or the coefficient form): roll and three-axis models "
            "need the full 3×3 inertia tensor [slices.mass] inertia"
        )
    layout = make_layout(vehicle, ts, options)
    bodies = attached_bodies(vehicle, ts, layout)
    part = body_part(ts, bodies)
    a_x = ts.axial_acceleration

    m_all = inertia_matrix(layout, part, bodies)
    c_all, k_all = elastic_terms(layout, ts)
    k_all = k_all + axial_stiffness(layout, a_x, part, bodies)
    k_all = k_all + thrust_stiffness(layout, vehicle, ts) + drag_stiffness(layout, ts)
    c_aero, k_aero, wind = aero_terms(layout, ts)
    c_all, k_all = c_all + c_aero, k_all + k_aero

    free = np.flatnonzero(~layout.prescribed)
    inputs, b = _inputs(layout, free, m_all, c_all, k_all, wind)
    outputs, cq, cv, ca, d = _outputs(layout, vehicle, ts, inputs)

    names = tuple(layout.names[i] for i in free)
    kinds = tuple(layout.kinds[i] for i in free)
    freqs = np.asarray(ts.modes.frequencies, dtype=float)
    mode_freq = {
        layout.names[c]: float(freqs[i])
        for c, i in zip(layout.mode_cols, layout.mode_indices, strict=True)
    }
    slosh = sorted(set(layout.slosh_models.values())) or ["none"]
    return PlantModel(
        coordinates=names,
        kinds=kinds,
        M=m_all[np.ix_(free, free)],
        C=c_all[np.ix_(free, free)],
        K=k_all[np.ix_(free, free)],
        B=b,
        inputs=inputs,
        outputs=outputs,
        Cq=cq[:, free],
        Cv=cv[:, free],
        Ca=ca[:, free],
        D=d,
        mode_frequencies=mode_freq,
        slice_name=ts.name,
        t=float(ts.t),
        plane=options.plane,
        formulation={
            "body": ts.modes.body.kind,
            "engine": options.engine,
            "slosh": "+".join(slosh),
        },
        mixing=layout.mixing,
        mixing_rows=layout.mixing_rows,
        axis_level=options.plane != "three_axis",
        mass_matrix_check=options.mass_matrix_check,
        name=f"{vehicle.name}/{ts.name}/{options.plane}",
    )


def _inputs(layout, free, m_all, c_all, k_all, wind):
    """Input names and the generalised-force matrix (n_free, m).

    Prescribed engine coordinates become three inputs each, ``δ`` (column ``−K_fp``), ``δ̇``
    (``−C_fp``) and ``δ̈`` (``−M_fp``); free ones get the actuator torque (unit generalised force
    on the nozzle angle); then the wind angles.
    """
    names: list[str] = []
    cols: list[np.ndarray] = []
    explicit: dict[str, np.ndarray] = {}
    for col in layout.engine_cols:
        name = layout.names[col]
        if layout.prescribed[col]:
            for suffix, mat in (("", k_all), ("_dot", c_all), ("_ddot", m_all)):
                names.append(name + suffix)
                cols.append(-mat[free, col])
        else:
            vec = np.zeros(layout.n)
            vec[col] = 1.0
            explicit[name.removesuffix(".delta") + ".torque"] = vec
    explicit.update(wind)
    for name, vec in explicit.items():
        names.append(name)
        cols.append(vec[free])
    b = np.column_stack(cols) if cols else np.zeros((free.size, 0))
    return tuple(names), b


def _outputs(layout, vehicle, ts, inputs):
    """Output names and maps over all coordinates, with prescribed coordinates folded into D."""
    rows = plant_outputs(layout, vehicle, ts)
    p = len(rows)
    cq = np.array([r.cq for r in rows]).reshape(p, layout.n)
    cv = np.array([r.cv for r in rows]).reshape(p, layout.n)
    ca = np.array([r.ca for r in rows]).reshape(p, layout.n)
    d = np.zeros((p, len(inputs)))
    for i, r in enumerate(rows):
        for name, value in r.du.items():
            d[i, inputs.index(name)] += value
    for col in np.flatnonzero(layout.prescribed):
        name = layout.names[col]
        for suffix, mat in (("", cq), ("_dot", cv), ("_ddot", ca)):
            d[:, inputs.index(name + suffix)] += mat[:, col]
    return tuple(r.name for r in rows), cq, cv, ca, d


def build_plants(
    vehicle: Vehicle, *, options: PlantOptions | None = None
) -> tuple[PlantModel, ...]:
    """:func:`build_plant` at every slice of ``vehicle``, in slice order.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    options : PlantOptions or None
        Plant formulation (None: the defaults).

    Returns
    -------
    tuple of PlantModel
        One plant per slice.
    """
    return tuple(build_plant(vehicle, ts, options=options) for ts in vehicle.slices)
