"""The simulation's report section and files; computation modules never import matplotlib."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from rocketlin.report import ReportSection
from rocketlin.report.simulation import simulation_section, write_simulation
from rocketlin.simulation import (
    Gust,
    InjectionOptions,
    InjectionWarning,
    SimulationOptions,
    WindProfile,
    injection_margins,
    simulate,
)

from .designs import RIGID, scheduled_quickstart


def test_section_and_files(tmp_path):
    v = scheduled_quickstart()
    wind = WindProfile(gusts=(Gust(start=34.0, duration=2.0, amplitude=9.0),))
    res = simulate(v, t_start=33.0, t_end=38.0, wind=wind, options=SimulationOptions(loop=RIGID))
    with pytest.warns(InjectionWarning, match="30 s run is shorter than"):  # kept short: speed
        inj = injection_margins(
            v,
            v.slices[1],
            options=InjectionOptions(
                loop=RIGID, dt=2e-3, duration=30.0, gain_step_db=3.0, delay_step=0.05, refine=1
            ),
        )
    section = simulation_section(res, injection=[inj])
    assert f"too short: the loop needs {inj.required_duration:.4g} s" in section.html
    assert isinstance(section, ReportSection)
    assert section.title.startswith("Time-domain simulation")
    assert section.html.count("<img") == 2 and "max-q" in section.html
    assert len(section.figures) == 2
    files = write_simulation(res, tmp_path / "sim", injection=[inj])
    names = {f.name for f in files}
    assert names == {"simulation.png", "injection.png", "simulation.json", "index.html"}
    doc = json.loads((tmp_path / "sim" / "simulation.json").read_text())
    assert doc["vehicle"] == "quickstart" and len(doc["t"]) == len(res.t)
    assert doc["injection"][0]["agrees"] is True


def test_computation_modules_do_not_import_matplotlib():
    code = (
        "import sys\n"
        "import rocketlin.simulation, rocketlin.vehicle.tracking, rocketlin.vehicle.interpolation\n"
        "import rocketlin.cli.commands.simulate\n"
        "print('matplotlib' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
