"""Command line: ``python -m monorail_model simulate S2 --out results/S2`` and friends.

Every option is validated before any work starts, against the ranges of :mod:`.limits`;
bad input exits with code 2 and one ``error:`` line naming the option or key and the value,
and leaves no output behind. Outputs are written atomically (:mod:`.output`).
"""
from __future__ import annotations

import argparse
import math
import re
import sys
import warnings
from pathlib import Path

from monorail_model.vehicle.limits import check_count, check_range
from monorail_model.vehicle.loader import InputError, show

DEFAULT_VEHICLE = "data/vehicles/reference.yaml"
DEFAULT_SCENARIOS = "data/scenarios.yaml"
DEFAULT_TRAIN = "data/trains/reference.yaml"
SIZE_UNITS = {"": 1, "B": 1, "KB": 1e3, "MB": 1e6, "GB": 1e9, "TB": 1e12}


def number(text: str, option: str, key: str) -> float:
    """A number typed for ``option``, checked against the range of ``key``."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise InputError(f"{option} = {show(text)} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{option} = {show(text)} is not finite")
    return check_range(key, value, option)


def whole(text: str, option: str, key: str = "count") -> int:
    """A whole number typed for ``option``, in the range of ``key``."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise InputError(f"{option} = {show(text)} is not a whole number") from None
    return check_count(value, option, key)


def grid(text: str, option: str, key: str, unit: str):
    """'10:90:81' -> 81 values from 10 to 90 (in the unit typed), each in the range of ``key``."""
    import numpy as np
    parts = str(text).split(":")
    if len(parts) != 3:
        raise InputError(f"{option} = {show(text)} must read start:stop:count, e.g. 10:90:81")
    lo = number(parts[0], f"{option} start", key)
    hi = number(parts[1], f"{option} stop", key)
    n = whole(parts[2], f"{option} count")
    if n > 1 and hi <= lo:
        raise InputError(f"{option} = {show(text)}: stop {hi:g} {unit} must exceed start {lo:g} {unit}")
    return np.linspace(lo, hi, n)


def size(text: str, option: str) -> float:
    """'1GB', '500 MB', '2e9' -> bytes (decimal units)."""
    m = re.fullmatch(r"\s*(\d+(?:\.\d*)?(?:[eE][+-]?\d+)?)\s*([kKmMgGtT]?[bB]?)\s*", str(text))
    value = float(m.group(1)) if m else 0.0
    if not 0 < value < 1e18:
        raise InputError(f"{option} = {show(text)} must be a size such as 1GB or 500MB")
    unit = m.group(2).upper()
    return value * SIZE_UNITS[unit if unit.endswith("B") or not unit else unit + "B"]


def track_class(text: str, option: str = "--track-class"):
    """An ISO 8608 class letter, or ``monorail``: the monorail track of data/tracks/monorail.yaml."""
    from monorail_model.track.randomtrack import CLASSES
    if text == "monorail":
        from monorail_model.track.monorail import load_track
        return load_track()
    if text not in CLASSES:
        raise InputError(f"{option} = {show(text)} is neither an ISO 8608 class ({', '.join(CLASSES)}) "
                         "nor 'monorail'")
    return text


def megabytes(n: float) -> str:
    return f"{n / 1e6:,.0f} MB" if n < 1e9 else f"{n / 1e9:,.1f} GB"


def memory_limit() -> float:
    """Bytes a run may hold: half of the memory available now (Linux), else 4 GB."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return 0.5 * 1024 * float(line.split()[1])
    except OSError:
        pass
    return 4e9


def cmd_simulate(args, progress) -> int:
    from monorail_model.reporting.output import out_folder, check_out_folder, save_figure, write_csv
    from monorail_model.integration.simulate import prepare_scenario, run_size, simulate
    from monorail_model.studies.summary import scenario_summary
    from monorail_model.studies.wheel_loads import wheel_load_indices

    dt = None if args.dt is None else number(args.dt, "--dt", "time_step")
    duration = None if args.duration is None else number(args.duration, "--duration", "duration")
    decimate = 1 if args.decimate is None else whole(args.decimate, "--decimate", "decimate")
    limit = size(args.max_output, "--max-output")
    progress.phase(f"checking {args.vehicle} and {args.scenarios}")
    scenario, model, track, dt, duration = prepare_scenario(
        args.vehicle, args.scenario, dt, duration, args.scenarios, names=("--dt", "--duration"),
        geometric_stiffness=not args.thesis_model, side_slip=args.side_slip)
    friction = None if args.friction is None else number(args.friction, "--friction", "friction")
    if args.nonlinear:
        from monorail_model.integration.nonlinear import element_arrays
        element_arrays(model, track, friction)          # refuses the thesis model, a bad mu
    elif friction is not None:
        raise InputError("--friction (the saturating side-slip law) needs --nonlinear")
    progress.log(f"the {model.description}" + (", nonlinear" if args.nonlinear else ""))
    out = check_out_folder(args.out or f"results/{scenario.name}")
    est = run_size(model, duration, dt, decimate)
    if est["memory"] > memory_limit():
        raise InputError(f"--duration = {duration:g} s at --dt = {dt:g} s is {est['steps']:,} steps and needs "
                         f"about {megabytes(est['memory'])} of memory, more than half of what is free "
                         f"({megabytes(memory_limit() * 2)}): shorten the run or raise the time step")
    if est["csv"] > limit:
        hint = math.ceil(est["csv"] * decimate / limit)
        raise InputError(f"time_histories.csv would be about {megabytes(est['csv'])} ({est['steps']:,} steps), "
                         f"over --max-output = {args.max_output}: pass --decimate {hint} (or more) "
                         "to keep every N-th step, or raise --max-output")
    import matplotlib
    matplotlib.use("Agg")
    from monorail_model.reporting.plots import plot_body_responses, plot_contact_forces

    kind = "nonlinear equations (compiled on the first run)" if args.nonlinear else "linear equations"
    progress.phase(f"integrating {scenario.name}: {est['steps']:,} steps of {dt:g} s, {kind}")
    result = simulate(model, track, duration, dt, scenario=scenario, nonlinear=args.nonlinear,
                      friction=friction)
    indices = wheel_load_indices(result)
    with out_folder(out) as folder:
        progress.phase(f"writing time_histories.csv (about {megabytes(est['csv'])}) and summaries to {folder}/")
        write_csv(result.to_dataframe(decimate), folder / "time_histories.csv", index=False)
        for name, table in scenario_summary(result).items():
            write_csv(table, folder / f"summary_{name}.csv")
        write_csv(indices.contacts, folder / "wheel_load_indices.csv", index=False)
        write_csv(indices.bogies, folder / "overturning.csv", index=False)
        progress.phase("plotting")
        for name, fig in (("car_body_and_bogies", plot_body_responses(result)),
                          ("contact_forces", plot_contact_forces(result))):
            fig.suptitle(f"{scenario.name}: {scenario.title}, {scenario.speed_kmh:g} km/h, "
                         f"{scenario.load_case}", fontsize=10)
            fig.tight_layout()
            save_figure(fig, folder / f"{name}.png", dpi=120)
    kept = "" if decimate == 1 else f" (every {decimate}th kept)"
    print(f"{scenario.name} ({model.description}): {result.t.size} steps of {result.dt:g} s{kept}; "
          f"files in {out}/")
    print("worst wheel loads: " + "; ".join(indices.describe()))
    return 0


def cmd_check(args, progress) -> int:
    """Validate a vehicle (and scenarios) and build every load case's model."""
    import pandas as pd

    from monorail_model.analysis.modal import modal_analysis
    from monorail_model.vehicle.model import build_model
    from monorail_model.track.scenarios import load_scenarios
    from monorail_model.analysis.static import static_response
    from monorail_model.vehicle.schema import load_vehicle

    vehicle = load_vehicle(args.vehicle)
    scenarios = load_scenarios(args.scenarios)
    for sc in scenarios.values():
        sc.check_load_case(vehicle)
    rows = []
    for lc in vehicle["load_cases"]:
        model = build_model(vehicle, lc, geometric_stiffness=not args.thesis_model)
        static = static_response(model)
        tyres = static.forces[static.forces.type == "running_tyre"].force
        modes = modal_analysis(model)
        rows.append({"load case": lc, "mass [t]": model.total_weight() / model.gravity / 1e3,
                     "lowest mode [Hz]": modes.frequencies_hz[0], "label": modes.labels[0],
                     "highest mode [Hz]": modes.frequencies_hz[-1],
                     "smallest tyre load [kN]": tyres.min() / 1e3})
    print(f"{vehicle.source}: {vehicle.name}; {len(scenarios)} scenarios in {args.scenarios} fit it; "
          f"the {model.description}")
    print(pd.DataFrame(rows).to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    return 0


def cmd_report(args, progress) -> int:
    from monorail_model.reporting.report import build_report

    pdf = True if args.pdf else (False if args.no_pdf else None)
    try:
        index = build_report(args.vehicle, args.out, args.scenarios, pdf=pdf, chapters=args.chapters,
                             force=args.force, progress=progress.phase)
    except RuntimeError as exc:                       # a chapter or a build failed: its log
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"report for {args.vehicle}: {index}")
    return 0


def cmd_map(args, progress) -> int:
    from monorail_model.reporting.output import check_out_folder, out_folder, save_figure, write_csv
    from monorail_model.studies.maps_design import speed_map, wavelength_map

    speeds = grid(args.speeds, "--speeds", "map speed", "km/h")
    wavelengths = grid(args.wavelengths, "--wavelengths", "map wavelength", "m")
    speed = number(args.speed, "--speed", "map speed")
    cls = track_class(args.track_class)
    out = check_out_folder(args.out)
    model, sc = _model_and_scenario(args, progress)
    progress.phase(f"speed map: {len(speeds)} speeds")
    with _runner(args) as runner:
        speed_table = speed_map(model, speeds, sc.vertical, sc.lateral, cls, executor=runner)
    progress.phase(f"wavelength map: {len(wavelengths)} wavelengths at {speed:g} km/h")
    lam = wavelength_map(model, speed, wavelengths, "vertical")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 1, figsize=(8, 6))
    for col in [c for c in speed_table.columns if c.endswith("peak [m/s²]") or "weighted" in c]:
        axes[0].plot(speed_table["speed [km/h]"], speed_table[col], label=col)
    axes[0].set_xlabel("speed [km/h]")
    axes[0].set_ylabel("largest floor acceleration [m/s²]")
    axes[0].legend(fontsize=7)
    for col in lam.columns[1:]:
        axes[1].semilogy(lam["wavelength [m]"], lam[col], lw=0.8, label=col)
    axes[1].set_xlabel(f"vertical wavelength [m] at {speed:g} km/h")
    axes[1].set_ylabel("|FRF| [(m/s²)/m]")
    axes[1].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    with out_folder(out) as folder:
        progress.phase(f"writing to {folder}/")
        write_csv(speed_table, folder / "speed_map.csv", index=False)
        write_csv(lam, folder / "wavelength_map.csv", index=False)
        save_figure(fig, folder / "maps.png", dpi=120)
    print(f"maps for {args.load_case} ({model.description}): {len(speed_table)} speeds, "
          f"{len(lam)} wavelengths; files in {out}/")
    return 0


def _model_and_scenario(args, progress):
    from monorail_model.vehicle.model import build_model
    from monorail_model.track.scenarios import get_scenario, load_scenarios
    from monorail_model.vehicle.schema import load_vehicle

    progress.phase(f"checking {args.vehicle} and {args.scenarios}")
    vehicle = load_vehicle(args.vehicle)
    sc = get_scenario(load_scenarios(args.scenarios), args.scenario)
    model = build_model(vehicle, args.load_case, geometric_stiffness=not args.thesis_model)
    progress.log(f"the {model.description}")
    return model, sc


def cmd_optimise(args, progress) -> int:
    import numpy as np
    import yaml

    from monorail_model.reporting.output import check_out_folder, out_folder, write_csv, write_text
    from monorail_model.studies.maps_design import (BOUNDS, design_sweep, optimise_design, stable_bounds,
                                                     track_name)
    from monorail_model.vehicle.model import build_model
    from monorail_model.vehicle.schema import load_vehicle

    sweep = whole(args.sweep, "--sweep", "sweep")
    speeds = [number(v, "--speed", "map speed") for v in str(args.speed).split(",")]
    cases = [c.strip() for c in str(args.load_case).split(",")]
    track = track_class(args.track_class)
    out = check_out_folder(args.out)
    progress.phase(f"checking {args.vehicle}")
    vehicle = load_vehicle(args.vehicle)
    geometric = not args.thesis_model
    models = [build_model(vehicle, lc, geometric_stiffness=geometric) for lc in cases]   # an unknown load case stops here
    bounds = dict(BOUNDS)
    if geometric:
        for lc in cases:
            b = stable_bounds(vehicle, lc)[0]
            bounds = {k: (max(bounds[k][0], b[k][0]), bounds[k][1]) for k in bounds}
    table = None
    if sweep:
        values = {k: np.geomspace(*bounds[k], sweep) for k in bounds}
        progress.phase(f"design sweep at {cases[0]}, {speeds[0]:g} km/h: {sweep ** len(bounds)} designs")
        with _runner(args) as runner:
            table = design_sweep(vehicle, values, cases[0], speeds[0], track, executor=runner,
                                 progress=progress.bar(sweep ** len(bounds), "design"), geometric_stiffness=geometric)
    progress.phase(f"optimisation over {len(cases)} load cases x {len(speeds)} speeds (SLSQP, epigraph form)")
    opt = optimise_design(vehicle, cases, speeds, track, bounds=bounds, geometric_stiffness=geometric)
    lines = [f"load cases {', '.join(cases)}; speeds {', '.join(f'{v:g}' for v in speeds)} km/h; "
             f"{track_name(track)} ({models[0].description}):"]
    lines += [f"  bounds: {k} {lo:.4g} to {hi:.4g}" for k, (lo, hi) in bounds.items()]
    lines += [f"  {k} = {v:.4g}" for k, v in opt.params.items()]
    lines += [f"  largest EN 12299 N_MV (PSD estimate) {opt.comfort:.3f}; KKT residual {opt.kkt_residual:.2g}",
              "  active: " + ("; ".join(opt.active) or "none (an interior optimum)")]
    lines += [f"  unreachable within the bounds: {k} (best scaled margin {v:.3g}, feasible >= 0)"
              for k, v in opt.unreachable.items()]
    record = {"load_cases": cases, "speeds_kmh": speeds, "track": args.track_class,
              "bounds": {k: [float(a), float(b)] for k, (a, b) in bounds.items()},
              "params": {k: float(v) for k, v in opt.params.items()}, "N_MV": float(opt.comfort),
              "unreachable": sorted(opt.unreachable)}
    with out_folder(out) as folder:
        progress.phase(f"writing to {folder}/")
        if table is not None:
            write_csv(table, folder / "design_sweep.csv", index=False)
        write_csv(opt.cases, folder / "optimum_cases.csv", index=False)
        write_csv(opt.quasi, folder / "optimum_quasi_static.csv", index=False)
        write_text(folder / "optimum.yaml", yaml.safe_dump(record, sort_keys=False))
        write_text(folder / "optimum.txt", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


def cmd_stability(args, progress) -> int:
    from monorail_model.vehicle.model import build_model
    from monorail_model.reporting.output import check_out_folder, out_folder, save_figure, write_csv, write_text
    from monorail_model.analysis.stability import critical_speed, stability_sweep
    from monorail_model.vehicle.schema import load_vehicle

    speeds = grid(args.speeds, "--speeds", "speed_kmh", "km/h")
    out = check_out_folder(args.out)
    progress.phase(f"checking {args.vehicle}")
    vehicle = load_vehicle(args.vehicle)
    model = build_model(vehicle, args.load_case, geometric_stiffness=not args.thesis_model)
    progress.phase(f"modes at {len(speeds)} speeds")
    sweep = stability_sweep(vehicle, args.load_case, speeds, geometric_stiffness=not args.thesis_model,
                            progress=progress.bar(len(speeds), "speed"))
    progress.phase(f"critical speed between {speeds.min():g} and {speeds.max():g} km/h")
    crit = critical_speed(vehicle, args.load_case, (speeds.min(), speeds.max()),
                          geometric_stiffness=not args.thesis_model)
    import matplotlib
    matplotlib.use("Agg")
    from monorail_model.reporting.plots import plot_stability
    fig = plot_stability(sweep)
    fig.suptitle(f"{vehicle.name}, {args.load_case}: damping with tyre side slip", fontsize=10)
    wide = sweep.pivot(index="speed [km/h]", columns="mode", values="damping ratio")
    wide.columns = [f"mode {j}: {sweep.label[sweep['mode'] == j].iloc[0]}" for j in wide.columns]
    text = f"{args.load_case} ({model.description} and tyre side slip): {crit.statement}"
    with out_folder(out) as folder:
        progress.phase(f"writing to {folder}/")
        write_csv(sweep, folder / "modes_vs_speed.csv", index=False)
        write_csv(wide, folder / "damping_vs_speed.csv")
        write_text(folder / "critical_speed.txt", text + "\n")
        save_figure(fig, folder / "damping_vs_speed.png", dpi=120)
    print(text)
    print(f"files in {out}/")
    return 0


def cmd_curve(args, progress) -> int:
    from monorail_model.vehicle.model import build_model
    from monorail_model.reporting.output import check_out_folder, out_folder, save_figure, write_csv, write_text
    from monorail_model.studies import curving
    from monorail_model.track.route import MAX_CANT_DEG, MIN_RADIUS, load_route
    from monorail_model.vehicle.schema import load_vehicle

    speed = number(args.speed, "--speed", "speed_kmh") / 3.6
    route = None
    if args.route:
        if args.radius is not None or args.cant is not None:
            raise InputError("--route takes the radius and cant from its file: leave out --radius and --cant")
        try:
            step = float(args.step)
        except ValueError:
            raise InputError(f"--step = {show(args.step)} is not a number") from None
        if not 0.5 <= step <= 100:
            raise InputError(f"--step = {show(args.step)} must lie between 0.5 and 100 m")
        route = load_route(args.route)
    else:
        if args.radius is None:
            raise InputError("give --radius (m, positive to the left) and --cant (degrees), or --route FILE")
        radius = float("inf") if args.radius in ("inf", "straight") else None
        if radius is None:
            try:
                radius = float(args.radius)
            except ValueError:
                raise InputError(f"--radius = {show(args.radius)} is not a number (or 'inf')") from None
            if not MIN_RADIUS <= abs(radius) < math.inf:
                raise InputError(f"--radius = {show(args.radius)} must be at least {MIN_RADIUS:g} m in magnitude")
        try:
            cant = float(args.cant or 0.0)
        except ValueError:
            raise InputError(f"--cant = {show(args.cant)} is not a number") from None
        if not abs(cant) <= MAX_CANT_DEG:
            raise InputError(f"--cant = {show(args.cant)} must lie within {MAX_CANT_DEG:g} degrees")
    out = check_out_folder(args.out)
    progress.phase(f"checking {args.vehicle}")
    vehicle = load_vehicle(args.vehicle)
    model = build_model(vehicle, args.load_case, geometric_stiffness=True)
    import matplotlib
    matplotlib.use("Agg")
    from monorail_model.reporting.plots import plot_curve_loads, plot_route_loads
    if route is None:
        progress.phase(f"quasi-static balance on R = {radius:g} m, cant {cant:g} deg, {3.6 * speed:g} km/h")
        state = curving.steady_curving(model, speed, radius=radius, cant_deg=cant)
        name, share = state.binding()
        idx = state.indices
        files = {"contacts.csv": state.contacts, "state.csv": state.summary().rename("value").to_frame(),
                 "indices_contacts.csv": idx.contacts, "indices_bogies.csv": idx.bogies,
                 "balance.csv": curving.balance(state)}
        fig = plot_curve_loads(state)
        lines = [f"{args.load_case} at {3.6 * speed:g} km/h on R = {radius:g} m, cant {cant:g} deg "
                 f"({model.description}, quasi-static)",
                 f"binding: {name} keeps {100 * share:.1f} % of its static load",
                 f"unbalanced lateral acceleration in the car body {state.unbalanced_acceleration:.3f} m/s^2 "
                 f"(track plane {state.nominal_unbalanced_acceleration:.3f} m/s^2)",
                 f"car body roll to the beam {1e3 * state.x[2]:.2f} mrad, sway {1e3 * state.x[0]:.1f} mm"]
        lines += idx.describe()[:-1]
    else:
        reach = float(abs(model.contacts["x"]).max()) + 1.0
        n = int((route.length - 2 * reach) // step) + 1
        progress.phase(f"quasi-static balance at {n} positions along {route.name}")
        states, table = curving.route_profile(model, route, speed, step, progress=progress.bar(n, "position"))
        i = int(table["binding_share"].idxmin())
        name, share, where = table.at[i, "binding"], float(table.at[i, "binding_share"]), float(table.at[i, "s_m"])
        files = {"route_profile.csv": table}
        fig = plot_route_loads(table)
        lines = [f"{args.load_case} at {3.6 * speed:g} km/h along {route.name} ({model.description}, "
                 "quasi-static)",
                 f"binding: {name} keeps {100 * share:.1f} % of its static load at s = {where:g} m",
                 f"largest unbalanced lateral acceleration {table['unbalanced_acceleration'].abs().max():.3f} m/s^2"]
    with out_folder(out) as folder:
        progress.phase(f"writing to {folder}/")
        for fname, frame in files.items():
            write_csv(frame, folder / fname, index=fname in ("state.csv", "balance.csv"))
        write_text(folder / "curve.txt", "\n".join(lines) + "\n")
        save_figure(fig, folder / "wheel_loads.png", dpi=120)
    print("\n".join(lines))
    print(f"files in {out}/")
    return 0


def _runner(args):
    """The study executor of ``--scheduler`` (a dask cluster) or ``--workers`` local processes."""
    from monorail_model.studies.executor import executor
    workers = None if args.workers is None else whole(args.workers, "--workers", "workers")
    return executor(args.scheduler, workers)


def _number_list(text: str, option: str, lo: float, hi: float, unit: str) -> list:
    """'100,300' -> [100.0, 300.0], each within [lo, hi]."""
    values = []
    for part in str(text).split(","):
        try:
            value = float(part)
        except ValueError:
            raise InputError(f"{option} = {show(text)}: {show(part)} is not a number") from None
        if not lo <= value <= hi:
            raise InputError(f"{option} = {show(text)}: {value:g} {unit} is outside {lo:g} to {hi:g} {unit}")
        values.append(value)
    return values


def cmd_curve_limits(args, progress) -> int:
    from monorail_model.vehicle.model import build_model
    from monorail_model.reporting.output import check_out_folder, out_folder, save_figure, write_csv, write_text
    from monorail_model.studies import curve_limits
    from monorail_model.track.route import MAX_CANT_DEG, MIN_RADIUS
    from monorail_model.vehicle.schema import load_vehicle

    radii = _number_list(args.radii, "--radii", MIN_RADIUS, 1e5, "m")
    cants = _number_list(args.cants, "--cants", 0.0, MAX_CANT_DEG, "degrees")
    out = check_out_folder(args.out)
    progress.phase(f"checking {args.vehicle}")
    vehicle = load_vehicle(args.vehicle)
    cases = [c.strip() for c in args.load_case.split(",")]
    models = {lc: build_model(vehicle, lc, geometric_stiffness=True) for lc in cases}
    n = len(models) * len(radii) * len(cants)
    progress.phase(f"allowed speeds of {n} curves (quasi-static)")
    with _runner(args) as runner:
        table = curve_limits.speed_limits(models, radii, cants, progress=progress.bar(n, "curve"), executor=runner)
    import matplotlib
    matplotlib.use("Agg")
    from monorail_model.reporting.plots import plot_speed_limits
    fig = plot_speed_limits(table)
    fig.suptitle(f"{vehicle.name}: allowed speed in curves (quasi-static)", fontsize=10)
    envelope = table[table["load_case"].str.startswith("all")]
    lines = [f"allowed speed over load cases {', '.join(cases)} (quasi-static):"]
    for _, row in envelope.iterrows():
        speed = "none" if row["allowed_speed_kmh"] != row["allowed_speed_kmh"] else f"{row['allowed_speed_kmh']:.1f} km/h"
        lines.append(f"  R {row['radius_m']:g} m, cant {row['cant_deg']:g} deg: {speed} ({row['binding_limit']}, "
                     f"{row['load_case']})")
    with out_folder(out) as folder:
        progress.phase(f"writing to {folder}/")
        write_csv(table, folder / "speed_limits.csv", index=False)
        write_csv(curve_limits.limits_table(), folder / "limits.csv", index=False)
        write_text(folder / "speed_limits.txt", "\n".join(lines) + "\n")
        save_figure(fig, folder / "speed_limits.png", dpi=120)
    print("\n".join(lines))
    print(f"files in {out}/")
    return 0


def cmd_bridge(args, progress) -> int:
    from monorail_model.vehicle.model import build_model
    from monorail_model.reporting.output import check_out_folder, out_folder, save_figure, write_csv, write_text
    from monorail_model.studies.bridge_study import (COMFORT_LEVELS, DECK_ACCELERATION, DEFLECTION_RATIO,
                                                     bridge_sweep, deck_cutoff_hz, resonance_speeds,
                                                     static_midspan)
    from monorail_model.track.beam import BeamSection, Spans
    from monorail_model.vehicle.schema import load_vehicle
    from monorail_model.vehicle.train import build_train, load_train

    spans_n = whole(args.spans, "--spans")
    cars = whole(args.cars, "--cars", "cars")
    speeds = grid(args.speeds, "--speeds", "speed_kmh", "km/h")
    try:
        span_length = float(args.span_length)
    except ValueError:
        raise InputError(f"--span-length = {show(args.span_length)} is not a number") from None
    if not 10.0 <= span_length <= 60.0:
        raise InputError(f"--span-length = {show(args.span_length)} must lie between 10 and 60 m")
    out = check_out_folder(args.out)
    if cars == 1 and args.train is None:
        progress.phase(f"checking {args.vehicle}")
        vehicle = load_vehicle(args.vehicle)
        system = build_model(vehicle, args.load_case, geometric_stiffness=True)
        what = "one car"
    else:
        train_file = args.train or DEFAULT_TRAIN
        progress.phase(f"checking {train_file}")
        spec = load_train(train_file)
        if args.vehicle != DEFAULT_VEHICLE:
            raise InputError(f"--vehicle = {show(args.vehicle)}: a train's cars are its train file's "
                             f"(vehicle: {spec['vehicle']} in {train_file}); give --train instead")
        system = build_train(spec, args.load_case, cars=cars)
        vehicle = system.vehicle
        what = f"{cars} car{'s' if cars > 1 else ''} ({spec['name']})"
    spans = Spans(BeamSection.of_vehicle(vehicle), span_length, count=spans_n)
    track = None
    if args.track == "monorail":
        from monorail_model.track.monorail import load_track
        track = load_track()
    elif args.track != "smooth":
        raise InputError(f"--track = {show(args.track)} must be 'smooth' or 'monorail'")
    progress.phase(f"{what} over {spans_n} spans of {span_length:g} m at {len(speeds)} speeds")
    table = bridge_sweep(system, spans, speeds, track=track, progress=progress.bar(len(speeds), "speed"))
    resonances = resonance_speeds(system, spans, top_kmh=float(max(speeds)))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for span in range(spans_n):
        axes[0].plot(table["speed_kmh"], table[f"span {span + 1} amplification"], label=f"span {span + 1}")
        axes[1].plot(table["speed_kmh"], table[f"span {span + 1} deck acceleration [m/s2]"], label=f"span {span + 1}")
    ends = [c for c in table.columns if c.startswith("floor b_v")]
    for column in ends:
        axes[2].plot(table["speed_kmh"], table[column], "--" if "rigid" in column else "-",
                     label=column.split(", ", 1)[1] if ", " in column else column)
    for _, r in resonances.iterrows():
        for ax in axes:
            ax.axvline(r["speed_kmh"], color="0.6" if "span passing" in r["excitation"] else "C3",
                       lw=0.6, ls=":")
    axes[0].set_ylabel("dynamic amplification\nof mid-span deflection")
    axes[1].set_ylabel(f"deck acceleration\n(to {deck_cutoff_hz(spans):.3g} Hz) [m/s²]")
    axes[2].set_ylabel("floor b_v, peak\nvertical [m/s²]")
    axes[2].set_xlabel("speed [km/h] (dotted: resonance speeds, red: load spacing, grey: span passing)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{args.load_case}: {what} over {spans_n} flexible spans of {span_length:g} m", fontsize=9)
    fig.tight_layout()
    daf = table[[f"span {i + 1} amplification" for i in range(spans_n)]].max(axis=1)
    deck = table[[f"span {i + 1} deck acceleration [m/s2]" for i in range(spans_n)]].max(axis=1)
    deflection = table[[f"span {i + 1} deflection [mm]" for i in range(spans_n)]].max(axis=1)
    worst_bv = max(table[c].max() for c in ends)
    level = next((word for word, limit in COMFORT_LEVELS.items() if worst_bv <= limit), "beyond acceptable")
    lines = [f"{args.load_case}, {what}, {spans_n} spans of {span_length:g} m (static mid-span deflection "
             f"{1e3 * static_midspan(system, spans):.3g} mm, first vertical frequency "
             f"{spans.frequencies('vertical', 1)[0] / (2 * math.pi):.3g} Hz)",
             f"largest dynamic amplification {daf.max():.4g} at {table.at[daf.idxmax(), 'speed_kmh']:g} km/h",
             f"EN 1990 A2 by analogy: deck acceleration up to {deck_cutoff_hz(spans):.3g} Hz at most "
             f"{deck.max():.3g} m/s^2 (limit {DECK_ACCELERATION['direct fastened']:g} m/s^2, direct fastened); "
             f"deflection at most {deflection.max():.3g} mm = L/{1e3 * span_length / deflection.max():.0f} "
             f"(limit L/{DEFLECTION_RATIO:g}); car floor b_v at most {worst_bv:.3g} m/s^2 ({level})",
             "resonance speeds [km/h]: " + "; ".join(
                 f"{r['excitation']}, k = {r['k']}: {r['speed_kmh']:.1f}" for _, r in resonances.iterrows())]
    with out_folder(out) as folder:
        progress.phase(f"writing to {folder}/")
        write_csv(table, folder / "bridge_vs_speed.csv", index=False)
        write_csv(resonances, folder / "resonance_speeds.csv", index=False)
        write_text(folder / "bridge.txt", "\n".join(lines) + "\n")
        save_figure(fig, folder / "bridge_vs_speed.png", dpi=120)
    print("\n".join(lines))
    print(f"files in {out}/")
    return 0


def cmd_sensitivity(args, progress) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from monorail_model.reporting.output import check_out_folder, out_folder, save_figure, write_csv, write_text
    from monorail_model.reporting.plots import plot_morris, plot_sobol
    import pandas as pd

    from monorail_model.studies import sensitivity as sens
    from monorail_model.vehicle.schema import load_vehicle

    n = sens.check_samples(whole(args.samples, "--samples", "sensitivity_samples"))
    trajectories = whole(args.trajectories, "--trajectories", "morris_trajectories")
    out = check_out_folder(args.out)
    progress.phase(f"checking {args.vehicle} and {args.ranges}")
    vehicle = load_vehicle(args.vehicle)
    ranges = sens.load_ranges(args.ranges, vehicle)
    d = len(ranges.quantities)
    chunks = out / "chunks"                 # every finished chunk, kept: a stopped study resumes from them
    if args.study == "curve":
        return _curve_study(args, progress, ranges, vehicle, trajectories, out, chunks)
    for kind in ("sobol", "morris"):
        held = len(list((chunks / kind).glob("chunk_*.npz"))) if (chunks / kind).is_dir() else 0
        if held:
            progress.log(f"resuming: {held} {kind} chunks already in {chunks / kind}")
    with _runner(args) as runner:
        progress.phase(f"Sobol: {n} base samples x ({d} + 2) = {n * (d + 2)} evaluations on {runner.name}")
        study = sens.sobol_study(ranges, n, vehicle=vehicle, progress=progress.bar(n * (d + 2), "evaluation"),
                                 executor=runner, store=chunks / "sobol")
        progress.phase(f"Morris: {trajectories} trajectories x ({d} + 1) = {trajectories * (d + 1)} evaluations")
        screening = sens.morris(ranges, trajectories, vehicle=vehicle, executor=runner, store=chunks / "morris",
                                progress=progress.bar(trajectories * (d + 1), "evaluation"))
    conv = study.convergence
    lines = [f"{vehicle.name}, {ranges.load_case}, {d} quantities of {ranges.source}, at {sens.SPEED_KMH:g} km/h "
             f"on {sens.TRACK_FILE}",
             f"Sobol (Saltelli, first and total order): N = {n}, {study.evaluations} evaluations; Morris: "
             f"{trajectories} trajectories",
             f"statically unstable samples (load factor < 1, kept): {round(study.unstable * study.evaluations)} of "
             f"{study.evaluations} ({100 * study.unstable:.2g} %)",
             f"convergence: largest total-order 95 % half-width {conv['largest ST half-width'].max():.3f} "
             f"(criterion {sens.MAX_HALF_WIDTH}): {'met' if conv['half-width ok'].all() else 'NOT met'}; "
             f"top {sens.TOP} the same at N/2 and N for {int(conv['ranking ok'].sum())} of {len(conv)} outputs"
             + "".join(f"; {r['output']}: reordered indices {'tied (their paired difference within its half-width)' if r['reordered indices tied'] else 'NOT tied'}"
                       for _, r in conv[~conv["ranking ok"]].iterrows())]
    for out_name, label in sens.OUTPUTS.items():
        b = study.bands.set_index("output").loc[out_name]
        lines.append(f"  {label}: median {b['p50']:.4g}, 5-95 % {b['p5']:.4g} to {b['p95']:.4g}; "
                     f"top: {', '.join(sens.top(study.indices)[out_name][:3])}")
    with out_folder(out) as folder:
        progress.phase(f"writing to {folder}/")
        write_csv(study.indices, folder / "sobol.csv", index=False)
        write_csv(study.half, folder / "sobol_half.csv", index=False)
        write_csv(study.gaps, folder / "ranking_gaps.csv", index=False)
        write_csv(conv, folder / "convergence.csv", index=False)
        write_csv(study.bands, folder / "bands.csv", index=False)
        write_csv(screening, folder / "morris.csv", index=False)
        base = sens.base_samples(study, ranges)
        write_csv(pd.DataFrame(base["quantities"] | base["outputs"]), folder / "base_samples.csv.gz", index=False,
                  float_format="%.10g", compression="gzip")
        write_csv(pd.DataFrame([{"base samples": n, "quantities": d, "evaluations": study.evaluations,
                                 "statically unstable": round(study.unstable * study.evaluations),
                                 "unstable fraction": study.unstable, "seed": sens.SEED,
                                 "morris trajectories": trajectories, "speed [km/h]": sens.SPEED_KMH,
                                 "load case": ranges.load_case}]), folder / "study.csv", index=False)
        write_text(folder / "sensitivity.txt", "\n".join(lines) + "\n")
        save_figure(plot_sobol(study.indices, sens.OUTPUTS), folder / "sobol.png", dpi=120)
        save_figure(plot_morris(screening, sens.OUTPUTS), folder / "morris.png", dpi=120)
    print("\n".join(lines))
    print(f"files in {out}/")
    return 0


def _curve_study(args, progress, ranges, vehicle, trajectories, out, chunks) -> int:
    """``sensitivity --study curve``: Morris screening of the allowed speed on one curve."""
    import matplotlib
    matplotlib.use("Agg")
    import numpy as np
    import pandas as pd
    from monorail_model.reporting.output import out_folder, save_figure, write_csv, write_text
    from monorail_model.reporting.plots import plot_morris
    from monorail_model.studies import sensitivity as sens

    d = sum(q.group == "vehicle" for q in ranges.quantities)
    with _runner(args) as runner:
        progress.phase(f"allowed speed on R {sens.CURVE_RADIUS:g} m, cant {sens.CURVE_CANT_DEG:g} deg: Morris, "
                       f"{trajectories} trajectories x ({d} + 1) = {trajectories * (d + 1)} quasi-static curve "
                       f"evaluations on {runner.name}")
        table, y, failed = sens.curve_morris(ranges, trajectories, vehicle=vehicle, executor=runner, store=chunks / "curve",
                                  progress=progress.bar(trajectories * (d + 1), "curve"))
    top = table.nlargest(5, "mu_star")
    lines = [f"{vehicle.name}, {ranges.load_case}: allowed speed on R {sens.CURVE_RADIUS:g} m, cant "
             f"{sens.CURVE_CANT_DEG:g} deg (quasi-static; 0: no speed allowed), Morris {trajectories} trajectories, "
             f"{len(y)} evaluations",
             f"allowed speed over the samples: median {np.median(y):.3g} km/h, 5-95 % {np.percentile(y, 5):.3g} to "
             f"{np.percentile(y, 95):.3g} km/h; no speed allowed in {int((y == 0).sum())} of {len(y)} "
             f"(no quasi-static balance found in {int(failed.sum())})",
             "largest mu* (km/h over the quantity's range): " + ", ".join(
                 f"{q} {m:.3g} +/- {c:.2g}" for q, m, c in zip(top["quantity"], top["mu_star"], top["mu_star_conf"]))]
    with out_folder(out) as folder:
        write_csv(table, folder / "morris_curve.csv", index=False)
        write_csv(pd.DataFrame({"allowed_speed_kmh": y, "no balance found": failed}), folder / "curve_speeds.csv",
                  index=False)
        write_text(folder / "curve.txt", "\n".join(lines) + "\n")
        save_figure(plot_morris(table, {"allowed_speed": f"allowed speed on R {sens.CURVE_RADIUS:g} m [km/h]"},
                                label_top=5), folder / "morris_curve.png", dpi=120)
    print("\n".join(lines))
    print(f"files in {out}/")
    return 0


class Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Help with the defaults shown and the descriptions as written."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m monorail_model",
        description="15-DOF straddle-type monorail car: simulations, maps, design studies and reports.")
    sub = parser.add_subparsers(dest="command", required=True)

    def command(name, func, help, description):
        p = sub.add_parser(name, help=help, description=description, formatter_class=Formatter)
        p.set_defaults(func=func)
        return p

    def inputs(p, scenarios=True):
        p.add_argument("--vehicle", default=DEFAULT_VEHICLE, help="vehicle file (YAML)")
        if scenarios:
            p.add_argument("--scenarios", default=DEFAULT_SCENARIOS, help="scenarios file (YAML)")

    quiet = {"action": "store_true", "help": "no progress lines"}

    def distributed(p):
        p.add_argument("--scheduler", default=None,
                       help="a dask.distributed scheduler, tcp://HOST:PORT, whose workers run the study "
                            "(default: local processes)")
        p.add_argument("--workers", default=None, help="local worker processes (default: one per core; 1: this process)")
    thesis = {"action": "store_true",
              "help": "the thesis model: no preload (geometric) stiffness (default: the complete model)"}

    def study(p, out):
        """The options the map and optimise commands share."""
        p.add_argument("--load-case", default="AW2", help="load case of the vehicle file")
        p.add_argument("--track-class", default="C", help="ISO 8608 class A-E of the random track, or "
                                                          "'monorail' (data/tracks/monorail.yaml)")
        p.add_argument("--out", default=out, help="output folder")
        p.add_argument("--thesis-model", **thesis)
        p.add_argument("--quiet", **quiet)
        distributed(p)
    sim = command("simulate", cmd_simulate, "run a track scenario by central difference and write CSV and PNG",
                  "Simulate a scenario of the scenarios file and write time_histories.csv "
                  "(one column per DOF and contact, units in the header), summary_*.csv "
                  "(peaks, RMS, tyre and wheel loads, dominant frequencies) and PNG plots.\n"
                  "The run's memory and the CSV's size are estimated first: a run needing more "
                  "than half the free memory is refused, and a CSV over --max-output unless "
                  "--decimate keeps only every N-th step.")
    sim.add_argument("scenario", help="scenario name, e.g. S1, S2, S3")
    sim.add_argument("--out", help="output folder (default results/<scenario>)")
    inputs(sim)
    sim.add_argument("--dt", help="time step in s (default: the scenarios file's simulation.time_step)")
    sim.add_argument("--duration", help="duration in s (default: the scenarios file's simulation.duration)")
    sim.add_argument("--decimate", help="write every N-th step of the histories (default 1: all)")
    sim.add_argument("--max-output", default="1GB", help="largest time_histories.csv to write")
    sim.add_argument("--thesis-model", **thesis)
    sim.add_argument("--side-slip", action="store_true",
                     help="the tyres' side slip at the scenario's speed (default: none)")
    sim.add_argument("--nonlinear", action="store_true",
                     help="finite rotations and contacts that cannot pull (default: the linear model)")
    sim.add_argument("--friction", help="with --nonlinear: side-slip force saturating at this "
                                        "friction coefficient times the normal load (default: linear law)")
    sim.add_argument("--quiet", **quiet)

    chk = command("check", cmd_check, "validate a vehicle and scenarios file and build every load case",
                  "Read and validate the vehicle and scenarios files, build the model of every load "
                  "case and print its mass, lowest and highest natural frequency and smallest static "
                  "tyre load. Errors name the file, the key and the value.")
    inputs(chk)
    chk.add_argument("--thesis-model", **thesis)

    rep = command("report", cmd_report, "run the chapters of the book for a vehicle and build HTML (and PDF)",
                  "Execute the chapters for the given vehicle (and scenarios) in OUT/source and "
                  "build the book into OUT/_build/html, and OUT/_build/latex when XeLaTeX is "
                  "installed. The committed notebooks are not changed. OUT must be new, empty, or "
                  "an earlier report's folder (with --force).")
    rep.add_argument("--vehicle", required=True, help="vehicle file (YAML)")
    rep.add_argument("--out", required=True, help="output folder")
    rep.add_argument("--scenarios", default=DEFAULT_SCENARIOS, help="scenarios file (YAML)")
    rep.add_argument("--chapters", help="comma-separated chapters of _toc.yml, e.g. "
                                        "book/05_static_eigen,book/06_simulation (default: all)")
    rep.add_argument("--force", action="store_true", help="replace an earlier report in OUT")
    rep.add_argument("--pdf", action="store_true", help="build the PDF too (needs XeLaTeX)")
    rep.add_argument("--no-pdf", action="store_true", help="HTML only")
    rep.add_argument("--quiet", action="store_true", help="no progress lines")

    mp = command("map", cmd_map, "speed and wavelength maps of the floor acceleration (from the FRF)",
                 "Largest floor acceleration against speed on the scenario's sinusoidal track and on "
                 "an ISO 8608 random track, and |FRF| against wavelength; writes speed_map.csv, "
                 "wavelength_map.csv and maps.png.")
    inputs(mp)
    mp.add_argument("--scenario", default="S2", help="sinusoidal profiles taken from this scenario")
    mp.add_argument("--speeds", default="10:90:81", help="speeds in km/h as start:stop:count")
    mp.add_argument("--speed", default="60", help="speed in km/h of the wavelength map")
    mp.add_argument("--wavelengths", default="1:40:400", help="wavelengths in m as start:stop:count")
    study(mp, "results/map")

    op = command("optimise", cmd_optimise, "air-spring design study and constrained optimisation",
                 "Optimise the air springs: minimise the largest EN 12299 N_MV (PSD estimate) over the "
                 "load cases and speeds given (comma-separated, e.g. --load-case AW0,AW2,AW3 --speed "
                 "40,60,80) under the tyre-load and stroke limits and the quasi-static constraints "
                 "(roll, sway, wheel loads under 1 m/s^2 lateral, lowest frequency: no worse than the "
                 "vehicle file's design); writes optimum.yaml, optimum.txt and the per-case tables. "
                 "--track-class takes an ISO 8608 class or 'monorail' (data/tracks/monorail.yaml); "
                 "--sweep N also evaluates an N^4 grid of designs at the first load case and speed "
                 "into design_sweep.csv.")
    inputs(op, scenarios=False)
    op.add_argument("--speed", default="60", help="speed(s) in km/h, comma-separated")
    op.add_argument("--sweep", default="0", help="grid points per air-spring parameter (0: no sweep)")
    study(op, "results/optimise")

    st = command("stability", cmd_stability, "damping of every mode against speed with tyre side slip",
                 "The modes of the car with its tyres' side slip at each speed (state-space "
                 "eigenvalues, each mode named by the car's mode without side slip), and the "
                 "critical speed by bisection to 0.1 km/h, or the statement that the car is stable "
                 "in the range; writes modes_vs_speed.csv, damping_vs_speed.csv, "
                 "damping_vs_speed.png and critical_speed.txt.")
    inputs(st, scenarios=False)
    st.add_argument("--load-case", default="AW2", help="load case of the vehicle file")
    st.add_argument("--speeds", default="5:150:30", help="speeds in km/h as start:stop:count")
    st.add_argument("--out", default="results/stability", help="output folder")
    st.add_argument("--thesis-model", **thesis)
    st.add_argument("--quiet", **quiet)

    cu = command("curve", cmd_curve, "quasi-static curve negotiation: wheel loads, roll, indices",
                 "The complete car at rest in the track-following frame of a steady curve (--radius "
                 "in m, positive to the left, --cant in degrees, positive raising the outer side) "
                 "or at every --step m along a route file (--route): the nonlinear balance with "
                 "contacts that cannot pull and the tyres' side slip. Writes contacts.csv (each "
                 "tyre's and wheel's load), state.csv (angles, sway, unbalanced lateral "
                 "acceleration, bogie yaw), the wheel-load indices, balance.csv (the vector-mechanics "
                 "check) and wheel_loads.png, or route_profile.csv and wheel_loads.png for a route; "
                 "prints the binding contact.")
    inputs(cu, scenarios=False)
    cu.add_argument("--radius", help="curve radius in m, positive to the left ('inf': straight)")
    cu.add_argument("--cant", help="cant in degrees, positive raising the outer side (default 0)")
    cu.add_argument("--route", help="route file (YAML, data/routes/); instead of --radius and --cant")
    cu.add_argument("--step", default="5", help="with --route: spacing of the positions in m")
    cu.add_argument("--speed", default="40", help="speed in km/h")
    cu.add_argument("--load-case", default="AW2", help="load case of the vehicle file")
    cu.add_argument("--out", default="results/curve", help="output folder")
    cu.add_argument("--quiet", **quiet)

    cl = command("curve-limits", cmd_curve_limits, "allowed speed in curves against radius and cant",
                 "The highest speed at which the complete car meets every safety limit (wheel contact, "
                 "tyre unloading, overturning; also standing) and comfort limit (unbalanced lateral "
                 "acceleration, jerk and EN 12299's P_CT in the transition built by the stated rule) on "
                 "a curve of each radius and cant, from the quasi-static balance, and the limit that "
                 "binds. Writes speed_limits.csv (radius, cant, load case, lowest and allowed speed, "
                 "binding limit), limits.csv (the limits and their sources), speed_limits.txt and "
                 "speed_limits.png.")
    inputs(cl, scenarios=False)
    cl.add_argument("--load-case", default="AW0,AW2,AW3", help="load cases, comma-separated")
    cl.add_argument("--radii", default=",".join(f"{r:g}" for r in (50, 75, 100, 150, 200, 300, 500, 700, 1000)),
                    help="radii in m, comma-separated")
    cl.add_argument("--cants", default="0,2,4,6", help="cants in degrees, comma-separated")
    cl.add_argument("--out", default="results/curve-limits", help="output folder")
    distributed(cl)
    cl.add_argument("--quiet", **quiet)

    br = command("bridge", cmd_bridge, "a car or a train over flexible track beams against speed",
                 "The linear car, or a train of 1-6 cars joined by couplers (--cars, --train), over a "
                 "chain of simply supported flexible spans (vertical, lateral and torsion modes) and off "
                 "again, at each speed, flexible and rigid: each span's largest mid-span deflection, "
                 "dynamic amplification and acceleration, EN 1990 A2's deck acceleration (by analogy), "
                 "and for the first and last car the least running-tyre load share, the floor's peak "
                 "vertical acceleration b_v and its weighted RMS accelerations; the resonance speeds. "
                 "Writes bridge_vs_speed.csv, resonance_speeds.csv, bridge.txt and bridge_vs_speed.png.")
    inputs(br, scenarios=False)
    br.add_argument("--spans", default="3", help="number of spans")
    br.add_argument("--cars", default="1", help="cars in the train, 1-6 (more than 1: the train file's cars)")
    br.add_argument("--train", default=None, help=f"train file (YAML; default {DEFAULT_TRAIN} when --cars > 1)")
    br.add_argument("--span-length", default="28", help="span length in m")
    br.add_argument("--speeds", default="20:100:41", help="speeds in km/h as start:stop:count")
    br.add_argument("--track", default="smooth", help="'smooth' or 'monorail' (data/tracks/monorail.yaml, seeded)")
    br.add_argument("--load-case", default="AW2", help="load case of the vehicle file")
    br.add_argument("--out", default="results/bridge", help="output folder")
    br.add_argument("--quiet", **quiet)
    se = command("sensitivity", cmd_sensitivity, "global sensitivity of the results to the assumed values",
                 "Sobol indices (Saltelli sampling, first and total order with 95 % confidence "
                 "half-widths, SALib) and Morris screening of the lowest mode's frequency and damping, "
                 "the static load factor, EN 12299's N_MV at 60 km/h on the monorail track, the running "
                 "tyres' unloading ratio and the guide wheels' margin to lift-off (3 sigma) over the "
                 "ranges of every assumed value (--ranges); the convergence check (every total-order "
                 "half-width <= 0.05, the top 5 the same at N/2 and N) and the outputs' bands. Writes "
                 "sobol.csv, sobol_half.csv, ranking_gaps.csv (the paired gaps between the top indices), convergence.csv, bands.csv, morris.csv, study.csv, base_samples.csv.gz (the N "
                 "base samples' quantities and results), sensitivity.txt, "
                 "sobol.png and morris.png; every finished chunk of evaluations is kept in OUT/chunks/, and a "
                 "study stopped part way resumes from them when run again with the same inputs.")
    se.add_argument("--vehicle", default=DEFAULT_VEHICLE, help="vehicle file (YAML)")
    se.add_argument("--ranges", default="data/vehicles/reference.ranges.yaml", help="ranges of the assumed values (YAML)")
    se.add_argument("--samples", default="1024", help="Sobol base samples N, a power of two (N (D + 2) evaluations)")
    se.add_argument("--trajectories", default="50", help="Morris trajectories")
    se.add_argument("--study", default="results", choices=("results", "curve"),
                    help="'results': Sobol and Morris of the six results; 'curve': the second study, Morris "
                         "screening of the allowed speed on a 100 m curve (quasi-static, about 1 s an evaluation)")
    distributed(se)
    se.add_argument("--out", default="results/sensitivity", help="output folder")
    se.add_argument("--quiet", **quiet)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"warning: {message}", file=sys.stderr)


def main(argv=None) -> int:
    """Run a command; bad input gives exit code 2 and one ``error:`` line on stderr."""
    from monorail_model.reporting.progress import Progress

    args = build_parser().parse_args(argv)
    progress = Progress(args.command, quiet=getattr(args, "quiet", False))
    previous = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        return args.func(args, progress)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    finally:
        progress.close()
        warnings.showwarning = previous
