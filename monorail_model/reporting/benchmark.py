"""Measurements of the package's speed, side by side in one process (``make bench`` and the
performance appendix). Timings are medians over repeats; ratios are against the baseline
measured in the same process."""
from __future__ import annotations

import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np
import pandas as pd

from monorail_model.integration.fast import simulate_batch
from monorail_model.vehicle.model import build_model
from monorail_model.track.scenarios import load_scenarios
from monorail_model.integration.simulate import central_difference, integrate_ivp, scenario_track, simulate


def median_time(fn, repeat: int) -> tuple[float, object]:
    """Median wall time (s) of ``fn()`` over ``repeat`` runs, and its last result."""
    times, out = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def baseline_loop(M, C, K, F, dt):
    """(b): the loop as the thesis' MATLAB script would be written: the matrices formed once,
    then each step a right-hand side and a solve of the effective matrix."""
    n = F.shape[0]
    x = np.zeros((n + 1, M.shape[0]))
    a0 = np.linalg.solve(M, F[0])
    x_prev = dt**2 / 2 * a0
    x_n = x[0]
    E, Kn, Kp = M / dt**2 + C / (2 * dt), K - 2 * M / dt**2, M / dt**2 - C / (2 * dt)
    for i in range(n):
        x_next = np.linalg.solve(E, F[i] - Kn @ x_n - Kp @ x_prev)
        x[i + 1] = x_next
        x_prev, x_n = x_n, x_next
    return x[:n]


def relative_error(x, ref) -> float:
    """Largest error over the DOFs, each relative to that DOF's peak."""
    return float((np.abs(x - ref).max(0) / np.abs(ref).max(0)).max())


def interleaved(runs: dict, repeat: int) -> dict:
    """Wall times (s) of each of ``runs`` (name: function), one untimed call each, then
    ``repeat`` rounds that call every run once in turn; {name: [times]}."""
    for fn in runs.values():
        fn()
    times = {name: [] for name in runs}
    for _ in range(repeat):
        for name, fn in runs.items():
            start = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - start)
    return times


def matmul_rate(size: int = 1024) -> float:
    """numpy's matrix-product rate on one core (GFLOP/s): a size x size product in a fresh
    process with one BLAS thread, best of five."""
    code = ("import time, numpy as np; a = np.random.rand({0}, {0}); b = np.random.rand({0}, {0}); a @ b; "
            "ts = []\nfor _ in range(5):\n    t0 = time.perf_counter(); a @ b; ts.append(time.perf_counter() - t0)\n"
            "print(2 * {0}**3 / min(ts) / 1e9)").format(size)
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    return float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                check=True).stdout)


def integrators(vehicle, scenarios_file, duration=20.0, dt=1e-3, repeat=5, scenario="S2",
                geometric_stiffness: bool = False) -> pd.DataFrame:
    """Side by side on one scenario, interleaved over ``repeat`` rounds (min and median):
    (a) the package's whole ``simulate()`` call (compiled, a sinusoidal input formed inside
    the kernel), with its input and kernel times apart, and the kernel alone on output
    memory already mapped (``attrs``); (a') the plain numpy loop over the same
    propagation matrices (the package's reference integrator, ``simulate.central_difference``,
    its input ``track.force`` apart); (b) the per-step solve (:func:`baseline_loop`, the
    thesis' MATLAB style); (c) solve_ivp at the
    loosest tolerance as accurate as (a). Errors against the package's numpy reference
    integrator and against a converged solution; on the thesis model by default, the model
    the targets were set on."""
    from monorail_model.integration.fast import central_difference_sine, prepare_sine
    sc = load_scenarios(scenarios_file)[scenario]
    model = build_model(vehicle, sc.load_case, geometric_stiffness=geometric_stiffness)
    track = scenario_track(model, sc)
    t = np.arange(int(round(duration / dt)) + 1) * dt
    x_conv, _ = integrate_ivp(model, track, t, rtol=1e-10, atol=1e-12)
    x_ref = simulate(model, track, duration, dt, method="numpy").x
    x_a = simulate(model, track, duration, dt).x
    err_a = relative_error(x_a, x_conv)
    chosen = None
    for rtol in np.geomspace(1e-2, 1e-8, 31):          # loosest first, factor 1.58 apart
        x_c, _ = integrate_ivp(model, track, t, rtol=rtol, atol=rtol * 1e-3)
        if relative_error(x_c, x_conv) <= err_a:
            chosen = rtol
            break
    kernel_times = []

    def kernel_run():
        parts = {}
        central_difference_sine(model.M, model.C, model.K, track, t.size, dt, timings=parts)
        kernel_times.append(parts["kernel"])

    warm_run, _ = prepare_sine(model.M, model.C, model.K, track, t.size, dt)
    warm_run()                                          # the output's pages mapped: the kernel alone
    solve_ivp_name = f"(c) solve_ivp DOP853, rtol {chosen:.2g}"
    runs = {"(a) package: simulate(), compiled": lambda: simulate(model, track, duration, dt),
            "(a) input only": lambda: track.sine_terms(t.size, dt),
            "(a) kernel only": kernel_run,
            "(a) kernel, output memory mapped": warm_run,
            "(a') plain numpy loop over the propagation matrices": lambda: central_difference(
                model.M, model.C, model.K, track.force(t), dt),
            "(a') input only (track.force)": lambda: track.force(t),
            "(b) per-step solve": lambda: baseline_loop(model.M, model.C, model.K, track.force(t), dt),
            solve_ivp_name: lambda: integrate_ivp(model, track, t, rtol=chosen, atol=chosen * 1e-3)}
    times = interleaved(runs, repeat)
    results = {"(a) package: simulate(), compiled": x_a,
               "(a') plain numpy loop over the propagation matrices": central_difference(model.M, model.C, model.K,
                                                                                          track.force(t), dt)[0],
               "(b) per-step solve": baseline_loop(model.M, model.C, model.K, track.force(t), dt),
               solve_ivp_name: integrate_ivp(model, track, t, rtol=chosen, atol=chosen * 1e-3)[0]}
    rows = [{"method": name, "min [s]": min(times[name]), "median [s]": statistics.median(times[name]),
             "error vs reference integrator": relative_error(x, x_ref), "error vs converged": relative_error(x, x_conv)}
            for name, x in results.items()]
    df = pd.DataFrame(rows)
    df["us per step"] = 1e6 * df["median [s]"] / t.size
    for key, label in (("(a')", "speed-up vs (a')"), ("(b)", "speed-up vs (b)"), ("(c)", "speed-up vs (c)")):
        base = df.loc[df["method"].str.startswith(key), "median [s]"].iloc[0]
        df[label] = base / df["median [s]"]
    df.attrs.update(steps=t.size, scenario=scenario, duration=duration, dt=dt, model=model.description,
                    input_a=statistics.median(times["(a) input only"]),
                    kernel_a=statistics.median(kernel_times[1:]), kernel_a_min=min(kernel_times[1:]),
                    kernel_mapped=min(times["(a) kernel, output memory mapped"]),
                    output_bytes=(3 * t.size + 2) * 16 * 8, first_touch=first_touch((3 * t.size + 2) * 16 * 8),
                    input_plain=statistics.median(times["(a') input only (track.force)"]),
                    error_a_vs_reference=relative_error(x_a, x_ref))
    return df


def batch(vehicle, scenarios_file, n_variants=1000, duration=20.0, dt=1e-3, scenario="S2", seed=0,
          repeat=3) -> pd.DataFrame:
    """:func:`simulate_batch` on ``n_variants`` air-spring variants (thesis model; their
    matrices from :func:`~monorail_model.vehicle.variants.build_variants`), the package's kernel
    ("unrolled") side by side with its baseline, the batch kernel the second performance
    issue started from ("loop"), interleaved over ``repeat`` rounds (min and median, the
    setup included); each row's flops a variant-step (:func:`batch_flops_per_step` for the
    inputs it forms its force from), GFLOP/s, and the largest difference between the two
    kernels' statistics relative to each statistic's peak. ``attrs``: peak traced memory
    of one unrolled run and what full histories would need (MB)."""
    from monorail_model.vehicle.variants import build_variants
    sc = load_scenarios(scenarios_file)[scenario]
    base = build_model(vehicle, sc.load_case)
    track = scenario_track(base, sc)
    rng = np.random.default_rng(seed)
    k_factor, c_factor = rng.uniform(0.6, 1.6, n_variants), rng.uniform(0.5, 2.0, n_variants)
    air = base.vehicle["suspension"]["air_spring"]      # every air spring's stiffness and damping scaled
    models = build_variants(base.vehicle, {f"suspension.air_spring.{key}": factor * air[key] for key, factor in
                                           (("vertical_stiffness", k_factor), ("lateral_stiffness", k_factor),
                                            ("longitudinal_stiffness", k_factor), ("vertical_damping", c_factor),
                                            ("lateral_damping", c_factor))}, sc.load_case, geometric_stiffness=False)
    names = {"unrolled": "package: simulate_batch (unrolled kernel)",
             "loop": "baseline: the batch kernel at the issue's start (kernel='loop')"}
    results = {}

    def run(kernel):
        return lambda: results.__setitem__(kernel, simulate_batch(models, track, duration, dt, kernel=kernel))
    times = interleaved({kernel: run(kernel) for kernel in names}, repeat)
    steps = int(round(duration / dt)) + 1
    stats = ("peak_x", "rms_x", "peak_a", "rms_a")
    diff = max(float(np.abs(getattr(results["unrolled"], f) - getattr(results["loop"], f)).max()
                     / np.abs(getattr(results["loop"], f)).max()) for f in stats)
    rows = []
    for kernel, label in names.items():
        flops = batch_flops_per_step(results[kernel].input_columns)
        med = statistics.median(times[kernel])
        rows.append({"run": label, "min [s]": min(times[kernel]), "median [s]": med,
                     "inputs a step": results[kernel].input_columns, "flops a variant-step": flops,
                     "GFLOP/s": n_variants * steps * flops / med / 1e9})
    table = pd.DataFrame(rows)
    table["speed-up vs baseline"] = table["median [s]"].iloc[1] / table["median [s]"]
    tracemalloc.start()
    simulate_batch(models, track, duration, dt)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    table.attrs.update(variants=n_variants, steps=steps, difference=diff, peak_memory_mb=peak / 1e6,
                       full_histories_mb=n_variants * steps * 15 * 8 * 3 / 1e6)
    return table


def batch_flops_per_step(inputs: int, ndof: int = 15) -> int:
    """Floating-point operations of one variant's step in a batch kernel: the 15 x 30
    propagation product and the force from ``inputs`` shared input columns (2 per input
    group for the group inputs r, r'; 4 for a sinusoidal track's sin and cos of its two
    profiles), 2 flops a term."""
    return 2 * ndof * (2 * ndof + inputs)


def derivation_times() -> dict:
    """Cold (empty cache, fresh process) and cached times of the symbolic derivation (s)."""
    code = ("import time; t0 = time.perf_counter(); import monorail_model as mm; "
            "from monorail_model.vehicle import lagrange; "
            "m = mm.build_model(mm.load_vehicle('data/vehicles/reference.yaml')); "
            "t1 = time.perf_counter(); lagrange.derive(m.elements); "
            "print(time.perf_counter() - t1)")
    from monorail_model.reporting.book import repo_root
    with tempfile.TemporaryDirectory() as home:
        env = dict(os.environ, HOME=home)
        run = [sys.executable, "-c", code]
        cold = float(subprocess.run(run, env=env, cwd=repo_root(), capture_output=True, text=True,
                                    check=True).stdout)
        warm = float(subprocess.run(run, env=env, cwd=repo_root(), capture_output=True, text=True,
                                    check=True).stdout)
    return {"cold [s]": cold, "from cache [s]": warm}


def nonlinear_compile_times() -> dict:
    """Cold (fresh process, empty code-generation and numba caches) and cached times (s) of
    the first nonlinear run: generating the kinematics from SymPy and compiling the kernel."""
    code = ("import time; from monorail_model.integration.simulate import prepare_scenario, simulate; "
            "sc, model, track, dt, T = prepare_scenario('data/vehicles/reference.yaml', 'S2', side_slip=True); "
            "t0 = time.perf_counter(); simulate(model, track, 0.1, dt, nonlinear=True); "
            "print(time.perf_counter() - t0)")
    from monorail_model.reporting.book import repo_root
    with tempfile.TemporaryDirectory() as home, tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, HOME=home, NUMBA_CACHE_DIR=cache)
        run = [sys.executable, "-c", code]
        times = [float(subprocess.run(run, env=env, cwd=repo_root(), capture_output=True, text=True,
                                      check=True).stdout) for _ in range(2)]
    return {"cold [s]": times[0], "from cache [s]": times[1]}


def nonlinear(vehicle, scenarios_file, repeat=5, scenario="S2", exudyn_duration=20.0) -> pd.DataFrame:
    """Warm wall times on one scenario (20 s at its time step), the complete model with side
    slip: the nonlinear run (whole ``simulate(..., nonlinear=True)`` call), the linear
    compiled kernel alone (``fast.central_difference_inputs``, same model and inputs) and the
    whole linear ``simulate`` call, and the Exudyn run of the same scenario with unilateral
    contacts (:func:`~monorail_model.validation.exudyn_car.simulate_exudyn`, its solver and step in the
    row's name; None to skip with ``exudyn_duration=0``)."""
    from monorail_model.integration.fast import central_difference_inputs
    from monorail_model.integration.simulate import prepare_scenario

    sc, model, track, dt, duration = prepare_scenario(vehicle, scenario, scenarios=scenarios_file,
                                                      side_slip=True)
    t = np.arange(int(round(duration / dt)) + 1) * dt
    ru, rdu = track.group_inputs(t)
    simulate(model, track, 0.1, dt, nonlinear=True)                    # compile before timing
    simulate(model, track, 0.1, dt)
    rows = []
    t_nl, res = median_time(lambda: simulate(model, track, duration, dt, nonlinear=True), repeat)
    rows.append(("nonlinear simulate() call", t_nl))
    t_k, _ = median_time(lambda: central_difference_inputs(model.M, model.C, model.K, track.Bk, ru,
                                                           track.Bc, rdu, dt), repeat)
    rows.append(("linear compiled kernel (fast.central_difference_inputs)", t_k))
    t_l, _ = median_time(lambda: simulate(model, track, duration, dt), repeat)
    rows.append(("linear simulate() call", t_l))
    if exudyn_duration:
        from monorail_model.validation import exudyn_car
        start = time.perf_counter()
        ex = exudyn_car.simulate_exudyn(vehicle, sc.load_case, track.inputs, exudyn_duration, dt,
                                        speed=sc.speed)
        t_ex = (time.perf_counter() - start) * duration / exudyn_duration
        rows.append((f"Exudyn, unilateral contacts ({ex.solver})", t_ex))
    df = pd.DataFrame(rows, columns=["run", "time [s]"])
    df["us per step"] = 1e6 * df["time [s]"] / t.size
    df["nonlinear / this"] = t_nl / df["time [s]"]
    df.attrs.update(steps=t.size, scenario=scenario, model=model.description)
    return df


def warm(vehicle_file="data/vehicles/reference.yaml", scenarios_file="data/scenarios.yaml",
         scenario="S1") -> dict:
    """Fill the caches that a fresh machine's first run pays for, the symbolic derivation
    (~/.cache/monorail_model) and the compiled kernels (numba's, beside the package); returns
    the seconds each took."""
    from monorail_model.vehicle import lagrange
    from monorail_model.vehicle.schema import load_vehicle

    start = time.perf_counter()
    sc = load_scenarios(scenarios_file)[scenario]
    model = build_model(load_vehicle(vehicle_file), sc.load_case)
    lagrange.derive(model.elements)
    times = {"derivation [s]": time.perf_counter() - start}
    start = time.perf_counter()
    track = scenario_track(model, sc)
    simulate(model, track, 0.1, sc.time_step, method="numba")
    simulate_batch([model], track, 0.1, sc.time_step)
    simulate(model, track, 0.1, sc.time_step, nonlinear=True)
    from monorail_model.integration.bridge import simulate_on_beam
    from monorail_model.track.beam import BeamSection, Spans
    simulate_on_beam(model, track, Spans(BeamSection.of_vehicle(model.vehicle), 28.0), {"vertical": 1}, 0.1,
                     sc.time_step, start=100.0)
    times["kernels [s]"] = time.perf_counter() - start
    return times


def nbval_times(root, workers: int = 2) -> tuple[float, pd.DataFrame]:
    """Wall time of ``pytest --nbval book/`` in ``root`` on ``workers`` processes, each
    chapter whole on one (pytest-xdist ``--dist loadfile``, as ``make test-book``; 0: this
    process, serially), and every cell's time from its ``--durations=0`` report (setup, the
    kernel start, counted with the cell)."""
    start = time.perf_counter()
    command = [sys.executable, "-m", "pytest", "-q", "--nbval", "book/", "--durations=0", "-p", "no:cacheprovider"]
    command += ["-n", str(workers), "--dist", "loadfile"] if workers else []
    proc = subprocess.run(command, cwd=root, capture_output=True, text=True)
    total = time.perf_counter() - start
    if proc.returncode:
        raise RuntimeError(f"pytest --nbval book/ failed:\n{proc.stdout[-3000:]}")
    line = re.compile(r"^([\d.]+)s (?:call|setup|teardown)\s+book/(\S+)\.ipynb::Cell (\d+)$", re.M)
    rows = [(m[2], int(m[3]), float(m[1])) for m in line.finditer(proc.stdout)]
    cells = pd.DataFrame(rows, columns=["chapter", "cell", "time [s]"])
    return total, cells.groupby(["chapter", "cell"], as_index=False).sum()


def first_touch(nbytes: int, repeat: int = 5) -> float:
    """Seconds to write ``nbytes`` of newly mapped memory minus the seconds to write it again
    (the page faults of a new array, what a run whose output is kept pays), median; the
    blocks are held until the end, so that none reuses a freed one."""
    extra, held = [], []
    for _ in range(repeat):
        block = np.empty(nbytes // 8)
        held.append(block)
        start = time.perf_counter()
        block.fill(1.0)
        first = time.perf_counter() - start
        start = time.perf_counter()
        block.fill(2.0)
        extra.append(first - (time.perf_counter() - start))
    return statistics.median(extra)


def fma_latency(n: int = 20_000_000) -> float:
    """Latency of one multiply-add on this machine (ns): a chain of ``n`` dependent
    x <- x a + b, compiled (numba, contraction allowed, no reassociation), best of three."""
    from numba import njit

    @njit(fastmath={"contract"})
    def chain(x, a, b, n):
        for _ in range(n):
            x = x * a + b
        return x
    chain(1.0, 0.5, 0.25, 10)
    best = np.inf
    for _ in range(3):
        start = time.perf_counter()
        chain(1.0, 0.999999, 1e-7, n)
        best = min(best, time.perf_counter() - start)
    return 1e9 * best / n


def chain_per_step(ndof: int = 15, profiles: int = 2) -> int:
    """Dependent multiply-adds in one step of the single-run sine kernel: each row's sum of
    2 ndof state terms and 2 profiles input terms is split into two chains
    (:func:`monorail_model.integration.unrolled._sum`), and every step needs the last."""
    return -(-(2 * ndof + 2 * profiles) // 2)


def flops_per_step(ndof: int = 15, profiles: int = 2) -> int:
    """Floating-point operations of one step of the single-run sine kernel: the propagation
    product with the rows padded to whole vectors (16 x 30 for 15 DOFs) and the force from
    the profiles' time bases (sin and cos of each profile, 16 rows), 2 flops a term."""
    from monorail_model.integration.unrolled import padded
    return 2 * padded(ndof) * (2 * ndof + 2 * profiles)


def back_memory(gib: float = 4.0) -> tuple[float, float]:
    """Touch and free ``gib`` GiB (at most half the free memory): on a virtual machine whose
    host backs the guest's memory only when first touched, a page's first touch costs about
    2 ms per MB (measured here: 4 GiB in 8 s the first time, 1.9 s after), and which of a
    run's fresh pages are backed already is chance, so a run's time swung between 16 and
    75 ms by that alone. Once touched, the pages stay backed. Returns the GiB touched and
    the seconds it took."""
    free = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") / 2**30
    gib = max(0.0, min(gib, free / 2))
    start = time.perf_counter()
    blocks = [np.ones(int(gib * 2**30 / 8 / 8)) for _ in range(8)]
    del blocks
    return gib, time.perf_counter() - start


def steady_heap() -> bool:
    """Fix glibc's allocator for the rest of this process: blocks up to 32 MB from the heap
    (no dynamic mmap threshold) and the heap never trimmed, so that a run's outputs reuse the
    memory the runs before it freed, as in a sweep over speeds. Otherwise the dynamic
    threshold and the trimming put the page faults of fresh memory (on this machine's virtual
    machine about 1 ms per MB) on one run or the other, by what ran before: measured, the
    flexible-beam kernel took 102 ms with its outputs touched beforehand and 102 + 60 ms
    without, in some runs and not others. False where glibc's mallopt is not there."""
    import ctypes
    import ctypes.util
    try:
        mallopt = ctypes.CDLL(ctypes.util.find_library("c")).mallopt
    except (OSError, AttributeError, TypeError):
        return False
    m_trim_threshold, m_mmap_threshold = -1, -3
    return bool(mallopt(m_mmap_threshold, 32 * 1024 * 1024)) and bool(mallopt(m_trim_threshold, 2**30))


def bridge_train(train_file="data/trains/reference.yaml", cars=4, spans=3, duration=20.0, dt=1e-3,
                 speed_kmh=20.0, repeat=5) -> pd.DataFrame:
    """A train of ``cars`` cars (AW2) on a smooth beam of ``spans`` flexible 28 m spans for
    ``duration`` s at ``dt`` (at ``speed_kmh``, so that the train is on the spans through the
    run), side by side with its baseline, the same train's rigid-beam run by the linear
    integrator's compiled kernel (``simulate``, inputs included), interleaved over
    ``repeat`` repeats (min and median); after two untimed rounds (compilation, and the heap
    grown to what the runs take), with the allocator steady (:func:`steady_heap`, for the rest
    of the process)."""
    heap = steady_heap()
    from monorail_model.integration.bridge import simulate_on_beam
    from monorail_model.studies.bridge_study import MODES
    from monorail_model.track.beam import BeamSection, Spans
    from monorail_model.track.inputs import TrackInput, ZeroProfile
    from monorail_model.vehicle.train import build_train
    train = build_train(train_file, "AW2", cars=cars)
    beam = Spans(BeamSection.of_vehicle(train.vehicle), 28.0, count=spans)
    track = TrackInput(train, ZeroProfile(), ZeroProfile(), speed_kmh / 3.6, lead_in=2.0)
    runs = {"flexible beam (simulate_on_beam, compiled loop)": lambda: simulate_on_beam(
                train, track, beam, MODES, duration, dt),
            "baseline: rigid beam (simulate, compiled linear kernel)": lambda: simulate(train, track, duration, dt)}
    times = {name: [] for name in runs}
    for _ in range(2):                 # compilation, and the heap grown to what the runs take
        for fn in runs.values():
            fn()
    for _ in range(repeat):
        for name, fn in runs.items():
            start = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - start)
    base = statistics.median(times["baseline: rigid beam (simulate, compiled linear kernel)"])
    rows = [{"run": name, "min [s]": min(t), "median [s]": statistics.median(t),
             "median / baseline": statistics.median(t) / base} for name, t in times.items()]
    table = pd.DataFrame(rows)
    table.attrs.update(steps=int(round(duration / dt)) + 1, cars=cars, spans=spans, dof=train.M.shape[0],
                       contacts=int(track.index.size), steady_heap=heap)
    return table


def study_throughput(evaluations: int = 8192, seed: int = 0, clusters=(1, 2), blas_as_is: bool = True) -> pd.DataFrame:
    """Evaluations per second of the sensitivity study's model evaluation
    (:func:`~monorail_model.studies.sensitivity.evaluate`, the same unit-cube samples each
    time) in this process (its BLAS on one thread, as in every worker, the speed-ups'
    baseline; and, given ``blas_as_is``, as it is, whose threads use the second core for the
    larger products), on 2 local worker processes, and on a dask.distributed LocalCluster
    (scheduler and workers on loopback) of each number of workers in ``clusters``; each
    executor's creation and warm-up apart (its workers start and run one chunk each, their
    imports and caches), the speed-up against this process, and whether every run's outputs
    equal this process's bit for bit."""
    from distributed import LocalCluster

    from monorail_model.reporting.book import repo_root
    from monorail_model.studies import sensitivity as sens
    from monorail_model.studies.executor import Executor, LocalExecutor, executor
    from monorail_model.track.monorail import load_track
    root = repo_root()
    vehicle = root / "data/vehicles/reference.yaml"
    ranges = sens.load_ranges(root / sens.RANGES_FILE, vehicle)
    track = load_track(root / sens.TRACK_FILE)
    u = np.random.default_rng(seed).random((evaluations, len(ranges.quantities)))
    rows, reference = [], None

    def timed(name, make, close=lambda: None):
        nonlocal reference
        start = time.perf_counter()
        runner = make()
        sens.evaluate(u[:sens.CHUNK * runner.workers], ranges, vehicle, track, executor=runner)     # warm-up
        ready = time.perf_counter()
        out = sens.evaluate(u, ranges, vehicle, track, executor=runner)
        end = time.perf_counter()
        runner.close()
        close()
        reference = out if reference is None else reference
        rows.append({"executor": name, "created and warmed [s]": ready - start, "evaluations": evaluations,
                     "time [s]": end - ready, "evaluations per second": evaluations / (end - ready),
                     "same outputs": all(np.array_equal(out[k], reference[k]) for k in out)})

    from threadpoolctl import threadpool_limits
    with threadpool_limits(1):               # as in every worker: the baseline of the speed-ups
        timed("this process, BLAS on one thread", Executor)
    if blas_as_is:
        timed("this process, BLAS threads as they are", Executor)
    timed("2 local processes", lambda: LocalExecutor(2))
    for workers in clusters:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None)
        timed(f"dask LocalCluster, {workers} worker{'s' if workers > 1 else ''}",
              lambda: executor(cluster.scheduler_address), cluster.close)
    table = pd.DataFrame(rows)
    table["speed-up"] = table["evaluations per second"] / table["evaluations per second"].iloc[0]
    return table
