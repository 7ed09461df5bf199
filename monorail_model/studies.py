"""Studies beyond the thesis, computed through the frequency response: ride comfort on
random track, speed and wavelength maps, suspension design sweeps and optimisation."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.optimize

from . import comfort
from .frf import floor_points, response_frf, response_psd, rms_from_psd
from .model import build_model, point_row
from .randomtrack import BAND, ISO8608, class_better, sample_profile
from .simulate import simulate
from .track import TrackInput
from .vehicle import InputError, Vehicle

AXES = {"vertical": ("z", "Wk"), "lateral": ("y", "Wd")}
DESIGN_KEYS = {"k_asz": "suspension.air_spring.vertical_stiffness",
               "c_asz": "suspension.air_spring.vertical_damping",
               "k_asy": "suspension.air_spring.lateral_stiffness",
               "c_asy": "suspension.air_spring.lateral_damping"}
BOUNDS = {"k_asz": (0.1e6, 1.0e6), "c_asz": (2e3, 50e3), "k_asy": (0.05e6, 0.5e6), "c_asy": (2e3, 50e3)}


def frequency_grid(speed: float, n: int = 1200, band=BAND) -> np.ndarray:
    """Log-spaced temporal frequencies (Hz) covering the profile band at ``speed`` (m/s)."""
    return np.geomspace(band[0] * speed, band[1] * speed, n)


def random_response(model, speed: float, vertical_class: str = "C", lateral_class: str | None = None,
                    frequencies=None) -> dict:
    """Stationary response on ISO 8608 track (vertical class; lateral one class better by
    default): for each floor point, the RMS and ISO 2631 weighted RMS acceleration and the
    Sperling index, vertical and lateral; the RMS dynamic load of every running tyre; the
    RMS stroke of every air spring. Vertical and lateral profiles are independent."""
    lateral_class = class_better(vertical_class) if lateral_class is None else lateral_class
    f = frequency_grid(speed) if frequencies is None else np.asarray(frequencies)
    psds = {"vertical": ISO8608(vertical_class), "lateral": ISO8608(lateral_class)}
    frfs = {d: response_frf(model, speed, f, d) for d in psds}
    rows = []
    for name, x, y, z in floor_points(model):
        row = {"point": name}
        for direction, (axis, weighting) in AXES.items():
            psd = sum(response_psd(frfs[d].point_acceleration(x, y, z, axis), f, speed, psds[d]) for d in psds)
            row[f"{direction} RMS [m/s²]"] = rms_from_psd(psd, f)
            row[f"{direction} weighted RMS [m/s²]"] = comfort.weighted_rms_from_psd(psd, f, weighting)
            row[f"{direction} Sperling Wz"] = comfort.sperling_from_psd(psd, f, direction)
        rows.append(row)
    e = model.elements
    tyres = {}
    for name in e.name[e.type == "running_tyre"]:
        psd = sum(response_psd(frfs[d].element_force(name), f, speed, psds[d]) for d in psds)
        tyres[name] = rms_from_psd(psd, f)
    strokes = {}
    for name in e.name[(e.type == "air_spring") & e.axis.isin(["z", "y"])]:
        psd = sum(response_psd(frfs[d].element_deflection(name), f, speed, psds[d]) for d in psds)
        strokes[name] = rms_from_psd(psd, f)
    return {"floor": pd.DataFrame(rows).set_index("point"), "tyre_rms_N": pd.Series(tyres),
            "stroke_rms_m": pd.Series(strokes), "frequencies": f, "frfs": frfs, "psds": psds}


def monte_carlo(model, speed: float, output, n_runs: int, duration: float, settle: float,
                vertical_class="C", lateral_class=None, dt: float = 1e-3, seed: int = 0) -> dict:
    """Mean square of ``output(result) -> signal`` over ``n_runs`` central-difference runs on
    independent seeded ISO 8608 profiles, skipping ``settle`` s after the trailing contact
    enters; returns the mean, its 95 % confidence half-width and the per-run values."""
    lateral_class = class_better(vertical_class) if lateral_class is None else lateral_class
    values = []
    lead = model.contacts.x.max() - model.contacts.x.min() + 10.0
    for k in range(n_runs):
        length = speed * duration + lead + 5.0
        v = sample_profile(ISO8608(vertical_class), length, seed=seed + 2 * k)
        l = sample_profile(ISO8608(lateral_class), length, seed=seed + 2 * k + 1)
        track = TrackInput(model, v, l, speed, lead_in=5.0)
        res = simulate(model, track, duration, dt)
        y = output(res)[res.t >= track.t_entry + settle]
        values.append(np.mean(y**2))
    values = np.array(values)
    half = 1.96 * values.std(ddof=1) / np.sqrt(n_runs)
    return {"mean_square": values.mean(), "ci95": half, "values": values}


def frf_against_simulation(model, speed: float, direction: str, wavelength: float, amplitude: float,
                           periods: int = 40) -> pd.DataFrame:
    """The floor acceleration amplitude at the excitation frequency two ways, per floor point:
    |H| A from the FRF, and the FFT peak of a central-difference run on an unbounded sinusoid
    of that direction, started on its steady state and lasting a whole number of periods."""
    from .response import steady_state
    from .spectrum import amplitude_spectrum
    from .track import SineProfile, ZeroProfile

    f = speed / wavelength
    sine, zero = SineProfile(amplitude, wavelength, bounded=False), ZeroProfile()
    track = TrackInput(model, sine if direction == "vertical" else zero,
                       zero if direction == "vertical" else sine, speed)
    T = periods / f
    dt = T / round(T / 1e-3)
    t = np.arange(int(round(T / dt)) + 1) * dt
    xs, vs, _ = steady_state(model, track, t)
    res = simulate(model, track, T, dt, x0=xs[0], v0=vs[0])
    frf = response_frf(model, speed, [f], direction)
    rows = []
    for name, x, y, z in floor_points(model):
        for axis in ("z", "y"):
            expected = abs(frf.point_acceleration(x, y, z, axis)[0]) * amplitude
            if expected == 0:
                continue
            c = point_row(model.bodies, "car", (x, y, z), axis)
            got = amplitude_spectrum((res.a @ c)[:-1], dt, n_peaks=1).peaks.amplitude.iloc[0]
            rows.append({"input": direction, "point": name, "axis": axis, "FRF [m/s²]": expected,
                         "FFT of simulation [m/s²]": got, "difference [%]": 100 * (got / expected - 1)})
    return pd.DataFrame(rows)


def sine_amplitudes(model, speed: float, vertical, lateral) -> pd.DataFrame:
    """Steady acceleration at the floor points on sinusoidal track (``vertical``, ``lateral``:
    profiles with amplitude and wavelength), per axis: peak, RMS and ISO 2631 weighted RMS."""
    rows = []
    profiles = {"vertical": vertical, "lateral": lateral}
    frf = {d: response_frf(model, speed, [speed / p.wavelength], d) for d, p in profiles.items()}
    for name, x, y, z in floor_points(model):
        row = {"point": name}
        for direction, (axis, weighting) in AXES.items():
            # each direction's input drives both axes; a different frequency each, so the
            # peak is at most the sum and the RMS adds in square
            comps = {d: abs(frf[d].point_acceleration(x, y, z, axis)[0]) * p.amplitude
                     for d, p in profiles.items()}
            gains = {d: abs(comfort.iso2631_weighting(weighting, [speed / p.wavelength])[0])
                     for d, p in profiles.items()}
            row[f"{direction} peak [m/s²]"] = sum(comps.values())
            row[f"{direction} RMS [m/s²]"] = np.sqrt(sum(c**2 for c in comps.values()) / 2)
            row[f"{direction} weighted RMS [m/s²]"] = np.sqrt(sum((gains[d] * c) ** 2 for d, c in comps.items()) / 2)
        rows.append(row)
    return pd.DataFrame(rows).set_index("point")


def speed_map(model, speeds_kmh, vertical=None, lateral=None, track_class=None) -> pd.DataFrame:
    """Largest floor acceleration against speed: on sinusoidal track (``vertical`` and
    ``lateral`` profiles) peak, RMS and ISO 2631 weighted RMS; on random track (``track_class``) RMS and ISO 2631
    weighted RMS and Sperling Wz."""
    rows = []
    for v_kmh in np.atleast_1d(speeds_kmh):
        V = v_kmh / 3.6
        row = {"speed [km/h]": v_kmh}
        if vertical is not None:
            amps = sine_amplitudes(model, V, vertical, lateral)
            for direction in AXES:
                for q in ("peak [m/s²]", "RMS [m/s²]", "weighted RMS [m/s²]"):
                    row[f"sine {direction} {q}"] = amps[f"{direction} {q}"].max()
        if track_class is not None:
            floor = random_response(model, V, track_class, frequencies=frequency_grid(V, 500))["floor"]
            for direction in AXES:
                for q in ("RMS [m/s²]", "weighted RMS [m/s²]", "Sperling Wz"):
                    row[f"random {direction} {q}"] = floor[f"{direction} {q}"].max()
        rows.append(row)
    return pd.DataFrame(rows)


def wavelength_map(model, speed_kmh: float, wavelengths, direction: str = "vertical") -> pd.DataFrame:
    """|FRF| of the floor acceleration per unit profile amplitude ((m/s^2)/m) against
    wavelength at a fixed speed, at the floor points, for one direction of irregularity."""
    V = speed_kmh / 3.6
    lam = np.asarray(wavelengths, float)
    frf = response_frf(model, V, V / lam, direction)
    axis = AXES[direction][0]
    out = {"wavelength [m]": lam}
    for name, x, y, z in floor_points(model):
        out[name] = np.abs(frf.point_acceleration(x, y, z, axis))
    return pd.DataFrame(out)


@dataclass
class DesignPoint:
    comfort: float        # largest ISO 2631 weighted RMS over the floor points, both axes (m/s^2)
    tyre_ratio: float     # largest RMS dynamic running-tyre load / static load
    stroke_z: float       # largest 3-sigma vertical air-spring stroke (m)
    stroke_y: float       # largest 3-sigma lateral air-spring stroke (m)


def design_vehicle(vehicle: Vehicle, params: dict) -> Vehicle:
    """The vehicle with air-spring parameters (``k_asz``, ``c_asz``, ``k_asy``, ``c_asy``)."""
    unknown = set(params) - set(DESIGN_KEYS)
    if unknown:
        raise InputError(f"unknown design parameter(s) {sorted(unknown)} (use {', '.join(DESIGN_KEYS)})")
    return vehicle.with_changes({DESIGN_KEYS[k]: float(v) for k, v in params.items()})


def evaluate_design(vehicle: Vehicle, params: dict, load_case: str, speed_kmh: float,
                    track_class: str = "C", frequencies=None) -> DesignPoint:
    """Comfort, tyre-load and stroke measures of one design on ISO 8608 track."""
    model = build_model(design_vehicle(vehicle, params), load_case)
    V = speed_kmh / 3.6
    res = random_response(model, V, track_class, frequencies=frequencies)
    floor = res["floor"]
    static = model.total_weight() / 8
    strokes = res["stroke_rms_m"]
    return DesignPoint(
        comfort=float(max(floor["vertical weighted RMS [m/s²]"].max(), floor["lateral weighted RMS [m/s²]"].max())),
        tyre_ratio=float(res["tyre_rms_N"].max() / static),
        stroke_z=float(3 * strokes[[n for n in strokes.index if "air_spring_z" in n]].max()),
        stroke_y=float(3 * strokes[[n for n in strokes.index if "air_spring_y" in n]].max()))


def design_sweep(vehicle: Vehicle, grid: dict, load_case: str, speed_kmh: float, track_class: str = "C",
                 progress=None) -> pd.DataFrame:
    """Every combination of the ``grid`` values ({parameter: values}); ``progress(n)`` is
    called after each design (a progress bar in the CLI)."""
    keys = list(grid)
    mesh = np.meshgrid(*[np.asarray(grid[k], float) for k in keys], indexing="ij")
    f = frequency_grid(speed_kmh / 3.6, 400)
    rows = []
    for values in zip(*[m.ravel() for m in mesh]):
        params = dict(zip(keys, values))
        point = evaluate_design(vehicle, params, load_case, speed_kmh, track_class, f)
        rows.append({**params, **point.__dict__})
        if progress:
            progress(1)
    df = pd.DataFrame(rows)
    df["feasible"] = (df.tyre_ratio <= 0.10) & (df.stroke_z <= 0.040) & (df.stroke_y <= 0.030)
    df["pareto"] = pareto_mask(df[["comfort", "tyre_ratio"]].to_numpy())
    return df


def pareto_mask(objectives: np.ndarray) -> np.ndarray:
    """Rows not dominated by any other (all objectives minimised)."""
    obj = np.asarray(objectives, float)
    keep = np.ones(len(obj), bool)
    for i in range(len(obj)):
        dominated = np.all(obj <= obj[i], axis=1) & np.any(obj < obj[i], axis=1)
        keep[i] = not dominated.any()
    return keep


@dataclass
class Optimum:
    """The optimum (``params``, its measures ``point``), the bounds and constraints active
    there, the constraints that no design within the bounds can meet (``unreachable``, with
    the best value reachable), and the optimiser's status."""

    params: dict
    point: DesignPoint
    active: list
    unreachable: dict
    success: bool
    message: str


LIMITS = {"tyre_ratio": (0.10, "RMS dynamic running-tyre load <= 10 % of static"),
          "stroke_z": (0.040, "3-sigma vertical air-spring stroke <= 40 mm"),
          "stroke_y": (0.030, "3-sigma lateral air-spring stroke <= 30 mm")}


def optimise_design(vehicle: Vehicle, load_case: str = "AW2", speed_kmh: float = 60.0,
                    track_class: str = "C", bounds: dict = BOUNDS, starts: int = 2, seed: int = 0) -> Optimum:
    """Minimise the largest weighted RMS floor acceleration subject to the limits of
    :data:`LIMITS`, over the air-spring ``bounds`` (SLSQP in log-scaled variables from
    several starts). A limit that no design within the bounds meets (its own minimum over
    the bounds exceeds it) is reported in ``unreachable`` and left out of the problem."""
    keys = list(bounds)
    lo = np.log(np.array([bounds[k][0] for k in keys]))
    hi = np.log(np.array([bounds[k][1] for k in keys]))
    f = frequency_grid(speed_kmh / 3.6, 250)
    cache = {}

    def point(u):
        key = tuple(np.round(np.clip(u, 0, 1), 10))
        if key not in cache:
            params = dict(zip(keys, np.exp(lo + np.array(key) * (hi - lo))))
            cache[key] = evaluate_design(vehicle, params, load_case, speed_kmh, track_class, f)
        return cache[key]

    rng = np.random.default_rng(seed)
    x0s = [np.full(len(keys), 0.5)] + [rng.uniform(0, 1, len(keys)) for _ in range(starts - 1)]
    box = [(0, 1)] * len(keys)
    unreachable = {}
    for name, (limit, text) in LIMITS.items():
        reach = min(scipy.optimize.minimize(lambda u: getattr(point(u), name), x0, method="L-BFGS-B",
                                            bounds=box, options={"maxiter": 40}).fun for x0 in x0s[:1])
        if reach > limit:
            unreachable[text] = reach
    cons = [{"type": "ineq", "fun": (lambda u, n=name, L=limit: 1 - getattr(point(u), n) / L)}
            for name, (limit, text) in LIMITS.items() if text not in unreachable]
    best = None
    for u0 in x0s:
        sol = scipy.optimize.minimize(lambda u: point(u).comfort, u0, method="SLSQP", bounds=box,
                                      constraints=cons, options={"maxiter": 50, "ftol": 1e-7})
        feasible = all(c["fun"](sol.x) >= -1e-4 for c in cons)
        if feasible and (best is None or sol.fun < best.fun):
            best = sol
    if best is None:
        raise RuntimeError("no design within the bounds meets the reachable limits")
    u = np.clip(best.x, 0, 1)
    p = point(u)
    params = dict(zip(keys, np.exp(lo + u * (hi - lo))))
    active = [f"{k} at its {'lower' if ui < 1e-3 else 'upper'} bound" for k, ui in zip(keys, u)
              if ui < 1e-3 or ui > 1 - 1e-3]
    for name, (limit, text) in LIMITS.items():
        if text not in unreachable and getattr(p, name) >= limit * (1 - 2e-3):
            active.append(f"constraint: {text}")
    return Optimum(params, p, active, unreachable, bool(best.success), str(best.message))
