"""Command line: ``python -m monorail_model simulate S2 --out results/S2`` and friends."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .vehicle import InputError

DEFAULT_VEHICLE = "data/vehicles/reference.yaml"
DEFAULT_SCENARIOS = "data/scenarios.yaml"


def cmd_simulate(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from tqdm import tqdm

    from .plots import plot_body_responses, plot_contact_forces
    from .scenarios import get_scenario, load_scenarios
    from .simulate import simulate_scenario
    from .summary import scenario_summary
    from .vehicle import load_vehicle

    vehicle = load_vehicle(args.vehicle)
    scenario = get_scenario(load_scenarios(args.scenarios), args.scenario)
    duration = scenario.duration if args.duration is None else args.duration
    dt = scenario.time_step if args.dt is None else args.dt
    out = Path(args.out or f"results/{scenario.name}")
    with tqdm(total=int(round(duration / dt)), unit="step", desc=scenario.name,
              disable=args.quiet or None, file=sys.stderr) as bar:
        result = simulate_scenario(vehicle, scenario, dt=args.dt, duration=args.duration,
                                   callback=bar.update)
    out.mkdir(parents=True, exist_ok=True)
    result.to_dataframe().to_csv(out / "time_histories.csv", index=False)
    for name, table in scenario_summary(result).items():
        table.to_csv(out / f"summary_{name}.csv")
    for name, fig in (("car_body_and_bogies", plot_body_responses(result)),
                      ("contact_forces", plot_contact_forces(result))):
        fig.suptitle(f"{scenario.name}: {scenario.title}, {scenario.speed_kmh:g} km/h, "
                     f"{scenario.load_case}", fontsize=10)
        fig.tight_layout()
        fig.savefig(out / f"{name}.png", dpi=120)
    print(f"{scenario.name}: {result.t.size} steps of {result.dt:g} s; files in {out}/")
    return 0


def cmd_report(args) -> int:
    from .report import build_report

    pdf = True if args.pdf else (False if args.no_pdf else None)
    index = build_report(args.vehicle, args.out, args.scenarios, pdf=pdf,
                         progress=None if args.quiet else lambda ch: print(f"running {ch}", file=sys.stderr))
    print(f"report for {args.vehicle}: {index}")
    return 0


def _range(text: str):
    """'10:90:81' -> 81 values from 10 to 90."""
    import numpy as np
    try:
        lo, hi, n = text.split(":")
        return np.linspace(float(lo), float(hi), int(n))
    except ValueError:
        raise InputError(f"range {text!r} must read start:stop:count, e.g. 10:90:81") from None


def cmd_map(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .model import build_model
    from .scenarios import get_scenario, load_scenarios
    from .studies import speed_map, wavelength_map
    from .vehicle import load_vehicle

    model = build_model(load_vehicle(args.vehicle), args.load_case)
    sc = get_scenario(load_scenarios(args.scenarios), args.scenario)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    speeds = speed_map(model, _range(args.speeds), sc.vertical, sc.lateral, args.track_class)
    speeds.to_csv(out / "speed_map.csv", index=False)
    lam = wavelength_map(model, args.speed, _range(args.wavelengths), "vertical")
    lam.to_csv(out / "wavelength_map.csv", index=False)
    fig, axes = plt.subplots(2, 1, figsize=(8, 6))
    for col in [c for c in speeds.columns if c.endswith("peak [m/s²]") or "weighted" in c]:
        axes[0].plot(speeds["speed [km/h]"], speeds[col], label=col)
    axes[0].set_xlabel("speed [km/h]")
    axes[0].set_ylabel("largest floor acceleration [m/s²]")
    axes[0].legend(fontsize=7)
    for col in lam.columns[1:]:
        axes[1].semilogy(lam["wavelength [m]"], lam[col], lw=0.8, label=col)
    axes[1].set_xlabel(f"vertical wavelength [m] at {args.speed:g} km/h")
    axes[1].set_ylabel("|FRF| [(m/s²)/m]")
    axes[1].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "maps.png", dpi=120)
    print(f"maps for {args.load_case}: {len(speeds)} speeds, {len(lam)} wavelengths; files in {out}/")
    return 0


def cmd_optimise(args) -> int:
    from tqdm import tqdm

    import numpy as np

    from .studies import BOUNDS, design_sweep, optimise_design
    from .vehicle import load_vehicle

    vehicle = load_vehicle(args.vehicle)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.sweep:
        grid = {k: np.geomspace(*BOUNDS[k], args.sweep) for k in BOUNDS}
        with tqdm(total=args.sweep ** 4, desc="designs", file=sys.stderr, disable=args.quiet or None) as bar:
            sweep = design_sweep(vehicle, grid, args.load_case, args.speed, args.track_class, progress=bar.update)
        sweep.to_csv(out / "design_sweep.csv", index=False)
    opt = optimise_design(vehicle, args.load_case, args.speed, args.track_class)
    lines = [f"load case {args.load_case}, {args.speed:g} km/h, ISO 8608 class {args.track_class}:"]
    lines += [f"  {k} = {v:.4g}" for k, v in opt.params.items()]
    lines += [f"  largest weighted RMS floor acceleration {opt.point.comfort:.3f} m/s^2",
              f"  RMS tyre load / static {opt.point.tyre_ratio:.3f}; 3-sigma strokes "
              f"{1e3 * opt.point.stroke_z:.1f} mm vertical, {1e3 * opt.point.stroke_y:.1f} mm lateral",
              "  active: " + ("; ".join(opt.active) or "none (an interior optimum)")]
    lines += [f"  unreachable within the bounds: {k} (best {v:.3g})" for k, v in opt.unreachable.items()]
    (out / "optimum.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m monorail_model",
        description="15-DOF straddle-type monorail car: simulations and reports.")
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser(
        "simulate", help="run a track scenario by central difference and write CSV and PNG",
        description="Simulate a scenario of the scenarios file and write time_histories.csv "
                    "(one column per DOF and contact, units in the header), summary_*.csv "
                    "(peaks, RMS, tyre and wheel loads, dominant frequencies) and PNG plots.")
    sim.add_argument("scenario", help="scenario name, e.g. S1, S2, S3")
    sim.add_argument("--out", help="output folder (default results/<scenario>)")
    sim.add_argument("--vehicle", default=DEFAULT_VEHICLE, help=f"vehicle file (default {DEFAULT_VEHICLE})")
    sim.add_argument("--scenarios", default=DEFAULT_SCENARIOS,
                     help=f"scenarios file (default {DEFAULT_SCENARIOS})")
    sim.add_argument("--dt", type=float, help="time step in s (default: the scenarios file's)")
    sim.add_argument("--duration", type=float, help="duration in s (default: the scenarios file's)")
    sim.add_argument("--quiet", action="store_true", help="no progress bar")
    sim.set_defaults(func=cmd_simulate)

    rep = sub.add_parser(
        "report", help="run every chapter of the book for a vehicle and build its HTML (and PDF)",
        description="Execute every chapter for the given vehicle (and scenarios) in OUT/source and "
                    "build the book into OUT/_build/html, and OUT/_build/latex when XeLaTeX is "
                    "installed. The committed notebooks are not changed.")
    rep.add_argument("--vehicle", required=True, help="vehicle file (YAML)")
    rep.add_argument("--out", required=True, help="output folder")
    rep.add_argument("--scenarios", default=DEFAULT_SCENARIOS, help=f"scenarios file (default {DEFAULT_SCENARIOS})")
    rep.add_argument("--pdf", action="store_true", help="build the PDF too (needs XeLaTeX)")
    rep.add_argument("--no-pdf", action="store_true", help="HTML only")
    rep.add_argument("--quiet", action="store_true", help="do not list the chapters as they run")
    rep.set_defaults(func=cmd_report)

    mp = sub.add_parser("map", help="speed and wavelength maps of the floor acceleration (from the FRF)",
                        description="Largest floor acceleration against speed on the scenario's sinusoidal "
                                    "track and on an ISO 8608 random track, and |FRF| against wavelength; "
                                    "writes speed_map.csv, wavelength_map.csv and maps.png.")
    mp.add_argument("--vehicle", default=DEFAULT_VEHICLE)
    mp.add_argument("--scenarios", default=DEFAULT_SCENARIOS)
    mp.add_argument("--scenario", default="S2", help="sinusoidal profiles taken from this scenario")
    mp.add_argument("--load-case", default="AW2")
    mp.add_argument("--track-class", default="C", help="ISO 8608 class A-E of the random track")
    mp.add_argument("--speeds", default="10:90:81", help="km/h as start:stop:count")
    mp.add_argument("--speed", type=float, default=60.0, help="km/h of the wavelength map")
    mp.add_argument("--wavelengths", default="1:40:400", help="m as start:stop:count")
    mp.add_argument("--out", default="results/map")
    mp.set_defaults(func=cmd_map)

    op = sub.add_parser("optimise", help="air-spring design study and constrained optimisation",
                        description="Optimise the air springs for ride comfort on ISO 8608 track under the "
                                    "tyre-load and stroke limits; --sweep N also evaluates an N^4 grid of "
                                    "designs (progress bar) into design_sweep.csv.")
    op.add_argument("--vehicle", default=DEFAULT_VEHICLE)
    op.add_argument("--load-case", default="AW2")
    op.add_argument("--speed", type=float, default=60.0, help="km/h")
    op.add_argument("--track-class", default="C")
    op.add_argument("--sweep", type=int, default=0, help="grid points per parameter (0: no sweep)")
    op.add_argument("--quiet", action="store_true")
    op.add_argument("--out", default="results/optimise")
    op.set_defaults(func=cmd_optimise)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
