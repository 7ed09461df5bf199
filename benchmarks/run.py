"""Benchmarks of the package (``make bench``): integrators side by side on scenario S2,
the batch integrator, the nonlinear run against the linear kernel and Exudyn, a train of four
cars on flexible beams against its rigid-beam run, the sensitivity study's evaluations per
second in this process, on local processes and on a dask LocalCluster, the nonlinear kernel's cold compile, the symbolic derivation and the nbval run (its time per chapter and
slowest cells), with the targets of the performance issues checked. Writes
benchmarks/results/*.csv; exits 1 if a target is missed.

    python benchmarks/run.py [--repeat 5] [--variants 1000] [--no-nbval]
"""
import argparse
import os
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from monorail_model.reporting import benchmark  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--variants", type=int, default=1000)
    parser.add_argument("--no-nbval", action="store_true", help="skip timing make test-book (pytest --nbval book/ on 2 processes)")
    args = parser.parse_args()
    out = ROOT / "benchmarks" / "results"
    out.mkdir(exist_ok=True)
    vehicle, scenarios = ROOT / "data/vehicles/reference.yaml", ROOT / "data/scenarios.yaml"
    pd.set_option("display.width", 160)

    gib, took = benchmark.back_memory()
    print(f"this machine's memory backed: {gib:.1f} GiB touched in {took:.1f} s (benchmark.back_memory)")
    rate = benchmark.matmul_rate()
    cores = os.cpu_count() or 1
    print(f"numpy matrix product on one core: {rate:.1f} GFLOP/s ({cores} cores)")
    table = benchmark.integrators(vehicle, scenarios, repeat=args.repeat)
    table.to_csv(out / "integrators.csv", index=False)
    at = table.attrs
    print(f"\nScenario S2, 20 s at 1 ms ({at['steps']} steps), {at['model']}, {args.repeat} interleaved rounds:")
    print(table.to_string(index=False))
    a = table.iloc[0]
    steps, lat = at["steps"], benchmark.fma_latency()
    km = at["kernel_mapped"]
    print(f"(a): input {1e3 * at['input_a']:.2f} ms ({100 * at['input_a'] / a['median [s]']:.1f} % of the call), "
          f"kernel in the call {1e3 * at['kernel_a']:.2f} ms median (first touch of its output included); "
          f"kernel on mapped memory {1e3 * km:.2f} ms = {1e9 * km / steps:.0f} ns a step "
          f"({benchmark.flops_per_step() * steps / km / 1e9:.1f} GFLOP/s against {rate:.0f} on a core); "
          f"(a') input (track.force) {1e3 * at['input_plain']:.1f} ms")
    print(f"    floors a step: latency {benchmark.chain_per_step()} dependent multiply-adds x {lat:.2f} ns = "
          f"{benchmark.chain_per_step() * lat:.0f} ns, throughput {benchmark.flops_per_step()} flops / {rate:.0f} GFLOP/s = "
          f"{benchmark.flops_per_step() / rate:.0f} ns; first touch of the {at['output_bytes'] / 1e6:.1f} MB output "
          f"(a caller that keeps every run) {1e3 * at['first_touch']:.1f} ms")

    b = benchmark.batch(vehicle, scenarios, n_variants=args.variants, repeat=min(args.repeat, 3))
    b["throughput floor [s]"] = b.attrs["variants"] * b.attrs["steps"] * b["flops a variant-step"] / (cores * rate * 1e9)
    b["fraction of the floor"] = b["throughput floor [s]"] / b["median [s]"]
    b.to_csv(out / "batch.csv", index=False)
    print(f"\nBatch: {b.attrs['variants']} variants x {b.attrs['steps']} steps, interleaved; "
          f"floor = flops / ({cores} cores x {rate:.1f} GFLOP/s):")
    print(b.to_string(index=False))
    print(f"largest difference of the statistics between the kernels: {b.attrs['difference']:.2g} of their peak; "
          f"peak traced memory {b.attrs['peak_memory_mb']:.0f} MB (full histories: {b.attrs['full_histories_mb']:.0f} MB)")
    pkg = b.iloc[0]

    nl = benchmark.nonlinear(vehicle, scenarios, repeat=args.repeat)
    nl.to_csv(out / "nonlinear.csv", index=False)
    print(f"\nNonlinear S2 ({nl.attrs['steps']} steps, {nl.attrs['model']}), medians of {args.repeat} runs:")
    print(nl.to_string(index=False))
    nc = benchmark.nonlinear_compile_times()
    print("Nonlinear kernel, first run:", ", ".join(f"{k} = {v:.3g}" for k, v in nc.items()))

    br = benchmark.bridge_train(repeat=args.repeat)
    br.to_csv(out / "bridge.csv", index=False)
    print(f"\n{br.attrs['cars']} cars ({br.attrs['dof']} DOF, {br.attrs['contacts']} contacts) on "
          f"{br.attrs['spans']} flexible spans, 20 s at 1 ms ({br.attrs['steps']} steps), {args.repeat} interleaved repeats"
          f"{', the heap steady (benchmark.steady_heap)' if br.attrs['steady_heap'] else ''}:")
    print(br.to_string(index=False))

    tp = benchmark.study_throughput()
    tp.to_csv(out / "study_throughput.csv", index=False)
    print(f"\nSensitivity study, {int(tp['evaluations'].iloc[0])} model evaluations per executor:")
    print(tp.to_string(index=False))
    best = tp["evaluations per second"].max()

    d = benchmark.derivation_times()
    print("\nSymbolic derivation:", ", ".join(f"{k} = {v:.3g}" for k, v in d.items()))
    extra = {f"derivation {k}": v for k, v in d.items()} | \
        {f"nonlinear compile {k}": v for k, v in nc.items()}
    if not args.no_nbval:
        benchmark.warm(vehicle, scenarios)            # time the chapters, not the caches
        total, cells = benchmark.nbval_times(ROOT, workers=2)
        cells.to_csv(out / "nbval_cells.csv", index=False)
        chapters = cells.groupby("chapter")["time [s]"].sum().sort_values(ascending=False)
        extra["make test-book [s]"], extra["slowest chapter [s]"] = total, chapters.iloc[0]
        extra["chapters' cells summed [s]"] = chapters.sum()
        print(f"\nmake test-book (pytest --nbval book/ on 2 processes): {total:.1f} s; its chapters' cells summed "
              f"(about a serial run's time) {chapters.sum():.1f} s; chapters [s]:")
        print(chapters.round(1).to_string())
        print("slowest cells:")
        print(cells.nlargest(10, "time [s]").round(2).to_string(index=False))
    pd.DataFrame([extra]).to_csv(out / "other.csv", index=False)

    margin = 1.2          # pass: beating each target by 20 %
    targets = {
        "(a) >= 10x faster than (a') (20 % margin: 12x)": a["speed-up vs (a')"] >= 10 * margin,
        "(a) >= 30x faster than (b) (36x)": a["speed-up vs (b)"] >= 30 * margin,
        "(a) equal to the reference integrator to 1e-11": a["error vs reference integrator"] <= 1e-11 / margin,
        "(a)'s sinusoidal input <= 20 % of the call (16.7 %)": at["input_a"] <= 0.2 / margin * a["median [s]"],
        "(c) tuned to (a)'s accuracy": table.iloc[3]["error vs converged"] <= a["error vs converged"],
        "batch >= 1.5x faster than the batch kernel at the issue's start (1.8x)": pkg["speed-up vs baseline"] >= 1.5 * margin,
        "batch >= 30 % of the throughput floor (36 %)": pkg["fraction of the floor"] >= 0.3 * margin,
        "batch equal to the baseline kernel to 1e-10": b.attrs["difference"] <= 1e-10,
        "derivation cold <= 3 s (2.5 s)": d["cold [s]"] <= 3 / margin,
        "derivation from cache <= 1 s": d["from cache [s]"] <= 1,
        "nonlinear S2 <= 20x the linear kernel": nl.iloc[0]["time [s]"] <= 20 * nl.iloc[1]["time [s]"],
        "nonlinear S2 >= 10x faster than Exudyn": len(nl) < 4 or nl.iloc[3]["time [s]"] >= 10 * nl.iloc[0]["time [s]"],
        "nonlinear cold compile <= 60 s": nc["cold [s]"] <= 60,
        "4 cars on 3 flexible spans <= 10x the rigid-beam run (8.3x)": br.iloc[0]["median / baseline"] <= 10 / margin,
        "study: 100,000 evaluations in <= 5 min on this machine (250 s)": 100_000 / best <= 300 / margin,
        "study: every executor gives this process's outputs bit for bit": bool(tp["same outputs"].all()),
    }
    if "make test-book [s]" in extra:
        targets["make test-book (pytest --nbval book/ on 2 processes) <= 60 s"] = extra["make test-book [s]"] <= 60
        targets["no chapter above 15 s in nbval"] = extra["slowest chapter [s]"] <= 15
    print()
    for name, ok in targets.items():
        print(f"{'PASS' if ok else 'MISS'}  {name}")
    pd.Series(targets).to_csv(out / "targets.csv", header=["met"])
    sys.exit(0 if all(targets.values()) else 1)


if __name__ == "__main__":
    main()
