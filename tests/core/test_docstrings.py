"""Every public function and class documents its parameters, float parameters with their unit.

In the style of python-control's docstring test: walk ``__all__`` of rocketlin and its
sub-packages, parse each docstring with numpydoc, and fail on a signature parameter missing from
the Parameters section, or a parameter typed ``float`` whose description names no unit (a
dimensionless one says so: "dimensionless", "relative", "fraction", "ratio", a count …).
"""

from __future__ import annotations

import importlib
import inspect
import re

import pytest

docscrape = pytest.importorskip("numpydoc.docscrape")

PACKAGES = ("rocketlin", "rocketlin.analysis", "rocketlin.loops", "rocketlin.plant",
            "rocketlin.vehicle", "rocketlin.blocks", "rocketlin.report", "rocketlin.plot",
            "rocketlin.design", "rocketlin.dispersions", "rocketlin.simulation",
            "rocketlin.structures")  # fmt: skip

UNIT = re.compile(
    r"(\b(s|ms|rad|deg|degrees?|dB|Hz|m|kg|N|Pa|W|J|K|seconds?|radians?|metres?|meters?)\b"
    r"|rad/s|1/s|m/s|kg·m|kg m|N·m|1/s²|m/s²|\[.+\]|°|per cent|%|dimensionless|relative|fraction"
    r"|ratio|factor|multiple|count|number of|unitless|in ``?unit|the unit|same units?|units? of)",
    re.IGNORECASE,
)


def _public():
    seen = {}
    for name in PACKAGES:
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", ()):
            obj = getattr(mod, attr, None)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                if getattr(obj, "__module__", "").startswith("rocketlin"):
                    seen.setdefault(f"{obj.__module__}.{obj.__qualname__}", obj)
    return seen


def _problems(obj) -> list[str]:
    if inspect.isclass(obj):
        if issubclass(obj, BaseException):
            return []
        doc = docscrape.ClassDoc(obj, config={"show_class_members": False})
        # dataclasses document their fields under Attributes (or Parameters)
        documented = {p.name for p in doc["Parameters"]} | {p.name for p in doc["Attributes"]}
        entries = list(doc["Parameters"]) + list(doc["Attributes"])
        try:
            sig = inspect.signature(obj)
        except (TypeError, ValueError):
            return []
    else:
        doc = docscrape.FunctionDoc(obj)
        documented = {p.name for p in doc["Parameters"]}
        entries = list(doc["Parameters"])
        sig = inspect.signature(obj)
    names = set()
    for e in entries:  # "a, b : float" documents both
        names |= {n.strip().lstrip("*") for n in e.name.split(",")}
    documented |= names
    out = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls") or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        if p.name.startswith("_"):
            continue
        if p.name not in documented:
            out.append(f"parameter {p.name!r} undocumented")
    for e in entries:
        if re.fullmatch(
            r"float( or None| or array_like|, optional)*", e.type.strip()
        ) and not UNIT.search(" ".join(e.desc) + " " + e.type):
            out.append(f"float parameter {e.name!r} without a unit")
    return out


PUBLIC = _public()

# Public API found without full parameter docs when this test was written: each must be fixed
# and removed from this list (the test fails when a listed name becomes clean, so the list only
# shrinks), and nothing new may join it.
KNOWN_GAPS: frozenset[str] = frozenset(
    {
        "rocketlin.analysis.classify.ClassifiedMargins",
        "rocketlin.analysis.classify.CriterionVerdict",
        "rocketlin.analysis.classify.LoopMode",
        "rocketlin.analysis.classify.evaluate_criteria",
        "rocketlin.analysis.crossings.Crossings",
        "rocketlin.analysis.crossings.find_crossings",
        "rocketlin.analysis.crossings.wrap_phase_deg",
        "rocketlin.analysis.disk.DiskMargin",
        "rocketlin.analysis.disk.disk_from_alpha",
        "rocketlin.analysis.disk.disk_margin",
        "rocketlin.analysis.grid.frequency_grid",
        "rocketlin.analysis.margins.delay_margin",
        "rocketlin.analysis.response.PreparedLoop",
        "rocketlin.blocks.actuators.actuator",
        "rocketlin.blocks.actuators.second_order_actuator",
        "rocketlin.blocks.control_law.mixing_from_spec",
        "rocketlin.blocks.delays.pade_coefficients",
        "rocketlin.blocks.delays.pade_phase_error_bound",
        "rocketlin.blocks.delays.pade_valid_frequency",
        "rocketlin.blocks.filters.butterworth",
        "rocketlin.blocks.filters.filter_from_spec",
        "rocketlin.blocks.filters.interpolate_schedule",
        "rocketlin.blocks.filters.lead_lag",
        "rocketlin.blocks.filters.lowpass2",
        "rocketlin.blocks.filters.notch",
        "rocketlin.blocks.filters.state_space_filter",
        "rocketlin.blocks.filters.transfer_function",
        "rocketlin.blocks.filters.zpk",
        "rocketlin.blocks.sensors.sensor_dynamics",
        "rocketlin.blocks.sensors.sensor_signal",
        "rocketlin.design.channels.loop_channels",
        "rocketlin.design.convex.ConvexOptions",
        "rocketlin.design.convex.convex_refine",
        "rocketlin.design.convex.disk_exclusion",
        "rocketlin.design.filter_design.FilterDesign",
        "rocketlin.design.filter_design.coupled_frequency",
        "rocketlin.design.filter_design.design_lead_lag",
        "rocketlin.design.filter_design.design_lowpass",
        "rocketlin.design.filter_design.design_notch",
        "rocketlin.design.law.filter_response",
        "rocketlin.design.law.loop_state_space",
        "rocketlin.design.law.path_responses",
        "rocketlin.design.midpoints.Midpoint",
        "rocketlin.design.midpoints.interpolate_slice",
        "rocketlin.design.midpoints.midpoints",
        "rocketlin.design.midpoints.same_configuration",
        "rocketlin.design.refine.RefineResult",
        "rocketlin.design.refine.initial_gains",
        "rocketlin.design.refine.placement_slacks",
        "rocketlin.design.rigid.place_pd",
        "rocketlin.design.rigid.place_pid",
        "rocketlin.design.rigid.placement_of",
        "rocketlin.design.rigid.rigid_loop",
        "rocketlin.design.rigid.rigid_margins",
        "rocketlin.design.rigid.rigid_plant",
        "rocketlin.design.schedule.build_schedule",
        "rocketlin.design.schedule.configuration_breaks",
        "rocketlin.design.schedule.controller_table",
        "rocketlin.design.schedule.with_schedule",
        "rocketlin.design.schedule.write_design",
        "rocketlin.design.smoothing.smooth_design",
        "rocketlin.design.starts.auto_filters",
        "rocketlin.design.starts.global_filters",
        "rocketlin.design.starts.placement_candidates",
        "rocketlin.design.summary.design_summary",
        "rocketlin.design.summary.filter_text",
        "rocketlin.design.surrogate.GridMargins",
        "rocketlin.design.surrogate.GridVerdict",
        "rocketlin.design.surrogate.slack_scale",
        "rocketlin.design.variants.LoadRelief",
        "rocketlin.design.variants.SteadyWind",
        "rocketlin.design.variants.drift_minimum_ka",
        "rocketlin.design.variants.load_relief_ka",
        "rocketlin.design.variants.steady_wind_response",
        "rocketlin.design.vehicle_design.DesignOptions",
        "rocketlin.design.vehicle_design.DesignTargets",
        "rocketlin.design.vehicle_design.SliceDesign",
        "rocketlin.design.verify.PointCheck",
        "rocketlin.design.verify.check_design",
        "rocketlin.design.verify.check_point",
        "rocketlin.dispersions.apply.case_columns",
        "rocketlin.dispersions.distributions.Discrete",
        "rocketlin.dispersions.distributions.Normal",
        "rocketlin.dispersions.distributions.TruncatedNormal",
        "rocketlin.dispersions.distributions.Uniform",
        "rocketlin.dispersions.engine.NicholsGrid",
        "rocketlin.dispersions.results.MarginStatistics",
        "rocketlin.dispersions.results.NicholsCloud",
        "rocketlin.dispersions.results.WorstCase",
        "rocketlin.dispersions.run.load_results",
        "rocketlin.dispersions.run.resolve_slices",
        "rocketlin.dispersions.spec.DispersionSpec",
        "rocketlin.dispersions.spec.find_dispersion_spec",
        "rocketlin.dispersions.spec.load_dispersion_spec",
        "rocketlin.dispersions.spec.load_vehicle_with_dispersions",
        "rocketlin.dispersions.targets.Target",
        "rocketlin.loops.breaking.default_break_points",
        "rocketlin.loops.breaking.loop_at_a_time",
        "rocketlin.loops.connect.closed_loop",
        "rocketlin.plant.builder.build_plants",
        "rocketlin.plant.mixing.engine_mixing",
        "rocketlin.plant.mixing.steering_engines",
        "rocketlin.plant.mixing.with_axis_inputs",
        "rocketlin.plant.reduction.residualize_modes",
        "rocketlin.plant.reduction.truncate_modes",
        "rocketlin.plot.nichols.exclusion_zone",
        "rocketlin.plot.nichols.nichols_offset",
        "rocketlin.plot.nyquist.compress_radius",
        "rocketlin.plot.nyquist.nyquist_plot",
        "rocketlin.plot.phase.anchor_frequency",
        "rocketlin.plot.phase.anchor_phase",
        "rocketlin.plot.quantities.MarginQuantity",
        "rocketlin.plot.quantities.quantity",
        "rocketlin.plot.quantities.worst_mode_verdict",
        "rocketlin.plot.response.frequency_response",
        "rocketlin.report.baseline.Baseline",
        "rocketlin.report.baseline.BaselineDiff",
        "rocketlin.report.baseline.BaselineLoop",
        "rocketlin.report.baseline.DiffRow",
        "rocketlin.report.baseline.compare_baseline",
        "rocketlin.report.baseline.diff_table_text",
        "rocketlin.report.baseline.read_baseline",
        "rocketlin.report.baseline.write_baseline",
        "rocketlin.report.export.margins_csv",
        "rocketlin.report.export.margins_document",
        "rocketlin.report.export.margins_json",
        "rocketlin.report.tables.Cell",
        "rocketlin.report.tables.MarginRow",
        "rocketlin.report.tables.margin_rows",
        "rocketlin.report.tables.status_of",
        "rocketlin.report.tables.summary_cells",
        "rocketlin.report.text.margin_table_text",
        "rocketlin.report.text.summary_table_text",
        "rocketlin.report.writer.default_report_folder",
        "rocketlin.simulation.actuator.LimitedActuator",
        "rocketlin.simulation.fem.beam_delivery",
        "rocketlin.simulation.fem.beam_mass_weight",
        "rocketlin.simulation.injection.MarginBracket",
        "rocketlin.simulation.injection.injection_margins",
        "rocketlin.simulation.simulate.SimulationOptions",
        "rocketlin.simulation.wind.Gust",
        "rocketlin.simulation.wind.load_wind",
        "rocketlin.vehicle.interpolation.event_slices",
        "rocketlin.vehicle.interpolation.flight_events",
        "rocketlin.vehicle.interpolation.grid_slices",
        "rocketlin.vehicle.loader.vehicle_from_dict",
        "rocketlin.vehicle.modefiles.convert.to_mode_set",
        "rocketlin.vehicle.model.Criteria",
        "rocketlin.vehicle.model.FilterSpec",
        "rocketlin.vehicle.model.GainSchedule",
        "rocketlin.vehicle.model.MassProperties",
        "rocketlin.vehicle.model.Sensor",
        "rocketlin.vehicle.model.SloshTank",
        "rocketlin.vehicle.model.Station",
        "rocketlin.vehicle.model.TimeSlice",
        "rocketlin.vehicle.model.Vehicle",
        "rocketlin.vehicle.summary.SliceSummary",
        "rocketlin.vehicle.summary.slice_summary",
        "rocketlin.vehicle.writer.write_vehicle",
    }
)


def test_the_walk_sees_the_main_entry_points():
    names = {k.rsplit(".", 1)[-1] for k in PUBLIC}
    assert {
        "load_vehicle",
        "tvc_loop",
        "stability_margins",
        "vehicle_margins",
        "write_report",
    } <= names
    assert len(PUBLIC) > 100


def test_parameters_documented_with_units():
    gaps = {name: _problems(obj) for name, obj in PUBLIC.items()}
    gaps = {name: p for name, p in gaps.items() if p}
    new = sorted(set(gaps) - KNOWN_GAPS)
    assert not new, "\n".join(f"{n}: {'; '.join(gaps[n])}" for n in new)
    fixed = sorted(KNOWN_GAPS - set(gaps))
    assert not fixed, f"now fully documented, remove from KNOWN_GAPS: {fixed}"


def test_the_check_catches_an_undocumented_parameter_and_a_unitless_float():
    def f(omega: float, gain: float, extra: int = 0) -> None:
        """Doc.

        Parameters
        ----------
        omega : float
            Frequency, rad/s.
        gain : float
            The gain.
        """

    problems = _problems(f)
    assert "parameter 'extra' undocumented" in problems
    assert "float parameter 'gain' without a unit" in problems
    assert not any("omega" in p for p in problems)


def test_top_level_api_has_no_gaps():
    import rocketlin

    top = {k for k, obj in PUBLIC.items() if obj.__name__ in rocketlin.__all__}
    top |= {k for k in PUBLIC if k.endswith((".write_report", ".vehicle_margins"))}
    assert top and not (top & KNOWN_GAPS)
