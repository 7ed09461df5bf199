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
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
