"""A slice given in coefficient form (μ_α, μ_c, N_α/m, T_c/m, (F − D)/m, l_c, planar mode
displacements and slopes per unit modal amplitude) builds the same loop as the same slice in
physical form: identical margins.

The coefficients are computed here by hand from the physical file's own numbers (not from the
loader): μ_α = N_α·l_α/I_yy, μ_c = T_c·l_c/I_yy, N_α = q̄·S·C_Nα, l_α = x_cp − x_cg,
l_c = x_cg − x_g; the modes' pitch-plane displacement φ = −t_z and slope σ = r_y (vehicles/
README.md, sign conventions), generalised mass 1 (the file's mass-normalised shapes).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from rocketlin.analysis import stability_margins
from rocketlin.errors import ModelError, VehicleDataError
from rocketlin.loops import tvc_loop
from rocketlin.plant import PlantOptions, build_plant
from rocketlin.vehicle import vehicle_from_dict

ROOT = Path(__file__).resolve().parents[2]
VEHICLES = ROOT / "vehicles"


def _physical() -> dict:
    return tomllib.loads((VEHICLES / "quickstart.toml").read_text(encoding="utf-8"))


def _coefficient_slice(sl: dict, x_g: float, *, thrust_force: bool) -> dict:
    mass = sl["mass"]["mass"]
    x_cg = sl["mass"]["cg"][0]
    i_yy = sl["mass"]["inertia"][1][1]
    aero = sl["aero"]
    n_alpha = sl["qbar"] * aero["ref_area"] * aero["cn_alpha"]
    t_c = sl["thrust"]["main"]
    l_c, l_a = x_cg - x_g, aero["x_cp"] - x_cg
    modes_doc = tomllib.loads((VEHICLES / sl["modes"]["file"]).read_text(encoding="utf-8"))
    m = modes_doc["modes"]
    modes = []
    for i, label in enumerate(m["labels"]):
        if not label.endswith(".pitch"):
            continue
        stations = {
            name: {"phi": -tab.get("tz", [0.0] * 9)[i], "sigma": tab.get("ry", [0.0] * 9)[i]}
            for name, tab in modes_doc["stations"].items()
        }
        entry = {
            "label": label.removesuffix(".pitch"),
            "frequency_hz": m["frequency_hz"][i],
            "damping": m["damping"][i],
            "stations": stations,
        }
        if thrust_force:  # T_c·φ(x_g)/M_i with M_i = 1
            entry["thrust_force"] = t_c * stations["gimbal"]["phi"] / m["generalised_mass"][i]
        else:
            entry["generalised_mass"] = m["generalised_mass"][i]
        modes.append(entry)
    out = {k: v for k, v in sl.items() if k not in ("mass", "aero", "thrust", "drag", "modes")}
    out["coefficients"] = {
        "mass": mass,
        "mu_alpha": n_alpha * l_a / i_yy,
        "mu_c": t_c * l_c / i_yy,
        "z_alpha": n_alpha / mass,
        "z_c": t_c / mass,
        "a_x": (t_c - sl.get("drag", 0.0)) / mass,
        "l_c": l_c,
        "modes": modes,
    }
    return out


def _coefficient_doc(*, thrust_force: bool = False) -> dict:
    doc = _physical()
    x_g = doc["stations"]["gimbal"]["x"]
    doc["slices"] = [_coefficient_slice(s, x_g, thrust_force=thrust_force) for s in doc["slices"]]
    return doc


def _load(doc):
    return vehicle_from_dict(doc, source="quickstart.toml", base_dir=VEHICLES)


@pytest.mark.parametrize("thrust_force", [False, True])
@pytest.mark.parametrize("axis", ["pitch", "yaw"])
def test_coefficient_form_gives_the_margins_of_the_physical_form(axis, thrust_force):
    phys, coef = _load(_physical()), _load(_coefficient_doc(thrust_force=thrust_force))
    assert {s.form for s in coef.slices} == {"coefficients"}
    for sp, sc in zip(phys.slices, coef.slices, strict=True):
        lp, lc = tvc_loop(phys, sp, axis=axis), tvc_loop(coef, sc, axis=axis)
        w = np.logspace(-2, 2.5, 400)
        gp, gc = lp.open_loop.response(w)[:, 0, 0], lc.open_loop.response(w)[:, 0, 0]
        np.testing.assert_allclose(gc, gp, rtol=1e-9, atol=1e-12 * np.abs(gp).max())
        rp = stability_margins(lp.system, delay=lp.delay)
        rc = stability_margins(lc.system, delay=lc.delay)
        assert rp.stable == rc.stable
        np.testing.assert_allclose(rc.gain_margins_db, rp.gain_margins_db, atol=1e-7)
        np.testing.assert_allclose(rc.phase_margins_deg, rp.phase_margins_deg, atol=1e-6)
        np.testing.assert_allclose(
            [c.frequency for c in rc.crossings.phase],
            [c.frequency for c in rp.crossings.phase],
            rtol=1e-8,
        )


def test_coefficient_slices_are_planar_only_and_exclusive_with_physical_keys():
    coef = _load(_coefficient_doc())
    with pytest.raises(ModelError, match="planar mass properties only"):
        build_plant(coef, coef.slices[0], options=PlantOptions(plane="three_axis"))
    doc = _coefficient_doc()
    doc["slices"][0]["drag"] = 10.0
    with pytest.raises(VehicleDataError, match=r"slices\[0\]\.coefficients: .*either in coeff"):
        _load(doc)
    doc = _coefficient_doc()
    del doc["slices"][1]["coefficients"]["modes"][0]["stations"]["gyro"]
    with pytest.raises(VehicleDataError, match="gyro"):
        _load(doc)
