"""A car or a train over flexible track beams: dynamic amplification, deck limits, resonance
speeds, and the cars' ride and wheel loads, flexible against rigid.

Each speed runs the linear car or train (:func:`~monorail_model.integration.bridge.simulate_on_beam`)
from the rigid approach over every span and off the last, on a smooth beam or on the monorail
track's irregularities (seeded), with the beam's modes and, for the ride, without. The dynamic
amplification is each span's largest mid-span deflection over the static one of the largest
crawl (the axle loads' static deflection, at the train's worst position).

The deck limits are EN 1990 Annex A2's for railway bridges, applied to a monorail beam by
analogy (its tyres run on the concrete, as a direct-fastened track's rails sit on it): the
peak deck acceleration counted up to max(30 Hz, 1.5 f_1, f_3) (A2.4.4.2.1(4)) against 5 m/s^2
(3.5 m/s^2 with ballast), the total vertical deflection against L/600 (A2.4.4.2.3(1)) and the
vertical acceleration in the car b_v against the comfort levels 1.0, 1.3 and 2.0 m/s^2 (A2.4.4.3).
The clauses' text could not be read here: the values are those commonly quoted, the 5 m/s^2
and 0.35 g (3.5 m/s^2) read in secondary sources (the chapter "Flexible beams and
vehicle-bridge interaction" names them). The deflections are the service train's, in place of
the annex's load model LM71.

Over many identical spans the run becomes periodic with the span-passing period L / V (the
periodic steady state, :func:`periodic_run`): its ride is EN 12299's N_MV of that period
repeated for 5 minutes (:func:`~monorail_model.analysis.comfort.en12299_nmv_periodic`).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from monorail_model.analysis.comfort import en12299_nmv_periodic, weighted_rms
from monorail_model.integration.bridge import simulate_on_beam
from monorail_model.studies.wheel_loads import indices_from_forces
from monorail_model.track.beam import Spans
from monorail_model.track.inputs import TrackInput, ZeroProfile
from monorail_model.vehicle.model import compression_sign, point_row
from monorail_model.vehicle.schema import InputError
from monorail_model.vehicle.train import Train

MODES = {"vertical": 6, "lateral": 3, "torsion": 7}   # by the convergence study of the beams chapter
DECK_ACCELERATION = {"direct fastened": 5.0, "ballasted": 3.5}   # m/s^2, EN 1990 A2.4.4.2.1(4) (as quoted)
DEFLECTION_RATIO = 600.0                                       # L / delta, EN 1990 A2.4.4.2.3(1)
COMFORT_LEVELS = {"very good": 1.0, "good": 1.3, "acceptable": 2.0}   # b_v m/s^2, EN 1990 A2.4.4.3 (as quoted)
DECK_POINTS = 16          # the deck acceleration is sought at L/16, 2L/16, ... 15L/16 of each span
LAST_JOINT_CLEARANCE = 1.0   # m: a periodic run stops with its front contact this far before the last span's end


def cars_of(system) -> list:
    """[(car number, its 15-DOF model, the row offset of its coordinates)] of a car or train."""
    if isinstance(system, Train):
        return [(i + 1, m, 15 * i) for i, m in enumerate(system.cars)]
    return [(1, system, 0)]


def car_contacts(system, track: TrackInput, car: int) -> np.ndarray:
    """The positions in the track's contacts of car ``car``'s contacts."""
    e = system.elements.iloc[track.index]
    return np.flatnonzero(e["car"].to_numpy() == car) if "car" in e else np.arange(len(e))


def deck_cutoff_hz(spans: Spans) -> float:
    """EN 1990 A2.4.4.2.1(4)'s highest frequency counted in the deck acceleration:
    max(30 Hz, 1.5 f_1, f_3) of the vertical modes."""
    f = spans.frequencies("vertical", 3) / (2 * math.pi)
    return float(max(30.0, 1.5 * f[0], f[2]))


def deck_acceleration(result, cutoff_hz: float | None = None) -> np.ndarray:
    """Each span's largest vertical deck acceleration over its length (n x spans, m/s^2):
    the modes up to ``cutoff_hz`` (default :func:`deck_cutoff_hz`) at the points j L / 16."""
    spans = result.spans
    cutoff = deck_cutoff_hz(spans) if cutoff_hz is None else cutoff_hz
    qa = result.modal_acceleration["vertical"]
    f = spans.frequencies("vertical", qa.shape[2]) / (2 * math.pi)
    keep = np.flatnonzero(f <= cutoff * (1 + 1e-12))
    xi = np.arange(1, DECK_POINTS) / DECK_POINTS
    shapes = np.sin(np.pi * np.outer(keep + 1, xi))              # kept modes x points
    return np.abs(qa[:, :, keep] @ shapes).max(axis=2)


def static_midspan(system, spans: Spans, step: float = 0.01) -> float:
    """The largest static mid-span deflection (m, downward) of one span under the running
    tyres' static loads as the car or train crawls over it (positions every ``step`` m)."""
    L, EI = spans.length, spans.section.bending_stiffness("vertical")
    e = system.elements
    tyres = (e["type"] == "running_tyre").to_numpy()
    x = e["x"].to_numpy(float)[tyres]
    P = -np.asarray(system.static_tension, float)[tyres]
    front = np.arange(0.0, L + x.max() - x.min() + step, step)
    xi = front[:, None] + x[None, :] - x.max()                   # tyre positions on the span
    on = (xi > 0) & (xi < L)
    beta = np.where(xi >= L / 2, L - xi, xi)
    w = np.where(on, P * beta * (L / 2) * (L**2 - beta**2 - L**2 / 4) / (6 * EI * L), 0.0)
    return float(w.sum(axis=1).max())


def floor_points(model) -> tuple:
    """The floor positions x (m from the car's centre) where b_v is sought: the centre, over
    the bogies (+-a) and the passenger area's ends (+-payload.length / 2)."""
    a = model.bodies.at["front", "x"]
    end = model.vehicle["payload"]["length"] / 2
    return (0.0, a, -a, end, -end)


def floor_rows(system, car: int, points=None) -> dict:
    """The floor's acceleration rows of car ``car``: {(x, axis): row over the system's
    coordinates} at the :func:`floor_points` by default."""
    model = cars_of(system)[car - 1][1]
    h = model.vehicle["outline"]["floor_height"]
    size = 15 * len(cars_of(system))
    rows = {}
    for x in (points if points is not None else floor_points(model)):
        for axis in "xyz":
            row = np.zeros(size)
            row[15 * (car - 1):15 * car] = point_row(model.bodies, "car", (x, 0.0, h), axis)
            rows[(x, axis)] = row
    return rows


def car_frequencies(model) -> dict:
    """The single car's car-body bounce and pitch frequencies (Hz, undamped)."""
    from monorail_model.analysis.modal import modal_analysis
    res = modal_analysis(model)
    return {name: float(res.frequencies_hz[res.find(f"car {name}")]) for name in ("bounce", "pitch")}


def resonance_speeds(system, spans: Spans, top_kmh: float = 100.0, orders: int = 3) -> pd.DataFrame:
    """The speeds (km/h, up to ``top_kmh``) at which the loads' repetition meets a beam or car
    frequency: the cars' spacing d passes at f_b d / k (k = 1, 2, ...: k beam periods fit the
    passing period; train only), the car's bogies 2a apart at f_b 2a / k, and the car crosses
    spans at f_car L / k (its bounce and pitch)."""
    model = cars_of(system)[0][1]
    fb = spans.frequencies("vertical", 1)[0] / (2 * math.pi)
    rows = []
    lengths = {"bogie spacing 2a": 2 * model.bodies.at["front", "x"]}
    if isinstance(system, Train) and system.count > 1:
        lengths = {"car spacing d": system.spacing} | lengths
    for name, d in lengths.items():
        for k in range(1, orders + 1):
            v = 3.6 * fb * d / k
            if v <= top_kmh:
                rows.append({"excitation": f"{name} = {d:.4g} m, beam f1 = {fb:.3g} Hz", "k": k, "speed_kmh": v})
    for name, f in car_frequencies(model).items():
        for k in range(1, orders + 1):
            v = 3.6 * f * spans.length / k
            if v <= top_kmh:
                rows.append({"excitation": f"span passing L = {spans.length:g} m, car {name} {f:.3g} Hz",
                             "k": k, "speed_kmh": v})
    return pd.DataFrame(rows, columns=["excitation", "k", "speed_kmh"])


def bridge_sweep(system, spans: Spans, speeds_kmh, dt: float = 1e-3, modes=None, track=None, seed: int = 1,
                 progress=None, rigid: bool = True) -> pd.DataFrame:
    """One row per speed (km/h): per span the largest mid-span deflection (mm), its dynamic
    amplification, its largest mid-span acceleration and EN 1990's deck acceleration (m/s^2);
    for every car the floor's largest vertical acceleration b_v (over :func:`floor_points`);
    for the first and the last car the least running-tyre load share and the floor centre's
    frequency-weighted RMS accelerations over the passage
    (EN 12299's Wb vertically, Wd laterally; a passage is too short for N_MV), flexible and
    (``rigid``) rigid. ``system``: a car or a :class:`~monorail_model.vehicle.train.Train`;
    ``track``: None (a smooth beam) or a MonorailTrack whose seeded profiles are superposed."""
    modes = dict(MODES if modes is None else modes)
    static = static_midspan(system, spans)
    rows = []
    cars = cars_of(system)
    ends = sorted({1, len(cars)})
    for v_kmh in np.atleast_1d(speeds_kmh):
        V = float(v_kmh) / 3.6
        if track is None:
            vertical = lateral = ZeroProfile()
        else:
            vertical, lateral = track.profiles(spans.count * spans.length + 60.0, seed=seed)
        inputs = TrackInput(system, vertical, lateral, V, lead_in=2.0)
        duration = (spans.count * spans.length + 2 * abs(inputs.s0) + 2.0) / V
        if duration / dt > 2e6:
            raise InputError(f"speed {v_kmh:g} km/h: {duration:.0f} s at dt = {dt:g} s is too long a run")
        runs = {"flexible": simulate_on_beam(system, inputs, spans, modes, duration, dt)}
        if rigid:
            runs["rigid"] = simulate_on_beam(system, inputs, spans, {}, duration, dt)
        flex = runs["flexible"]
        row = {"speed_kmh": float(v_kmh),
               "alpha": V / (2 * spans.frequencies("vertical", 1)[0] / (2 * np.pi) * spans.length)}
        deflection = -flex.midspan("vertical")
        accel = flex.midspan("vertical", "acceleration")
        deck = deck_acceleration(flex)
        for span in range(spans.count):
            row[f"span {span + 1} deflection [mm]"] = 1e3 * deflection[:, span].max()
            row[f"span {span + 1} amplification"] = deflection[:, span].max() / static
            row[f"span {span + 1} acceleration [m/s2]"] = np.abs(accel[:, span]).max()
            row[f"span {span + 1} deck acceleration [m/s2]"] = deck[:, span].max()
        for label, run in runs.items():
            for car, _, _ in cars:
                suffix = f"{label}" if len(cars) == 1 else f"car {car}, {label}"
                floor = floor_rows(system, car)
                az = np.stack([run.car.a @ r for (x, axis), r in floor.items() if axis == "z"])
                row[f"floor b_v [m/s2], {suffix}"] = np.abs(az).max()
                if car not in ends:
                    continue
                mine = car_contacts(system, inputs, car)
                e = system.elements.iloc[inputs.index[mine]]
                tyres = mine[(e["type"] == "running_tyre").to_numpy()]
                load = run.tension[:, tyres] / run.tension[0, tyres]
                row[f"least tyre load share, {suffix}"] = load.min()
                centre = {axis: run.car.a @ floor[(0.0, axis)] for axis in "yz"}
                row[f"floor a_wz [m/s2], {suffix}"] = weighted_rms(centre["z"], dt, "Wb_EN12299")
                row[f"floor a_wy [m/s2], {suffix}"] = weighted_rms(centre["y"], dt, "Wd")
        rows.append(row)
        if progress is not None:
            progress(1)
    return pd.DataFrame(rows)


def periodic_run(system, spans: Spans, speed_kmh: float, modes=None, beam_profile=None, dt: float = 1e-3,
                 rigid: bool = True) -> pd.DataFrame:
    """The periodic steady state over ``spans`` (at least 20 identical spans): the run from
    the approach until the front contact is 1 m before the last span's end, at a time step made
    a whole fraction of the span-passing period L / V (at most ``dt``). Its last period, while
    every contact is on the spans, gives each car's EN 12299 N_MV (that period repeated) at the
    floor's centre and the larger over its bogies, its floor b_v (over :func:`floor_points`) and
    its wheel-load indices; ``periodicity`` is the largest change of the floor's vertical
    acceleration from the period before, over its largest value.
    ``beam_profile``: None (a smooth beam) or the beams' own periodic profile (camber,
    joints: ``MonorailTrack.beam_profile``), which must have the spans' length."""
    if spans.count < 20:
        raise InputError(f"a periodic steady state needs at least 20 identical spans, got {spans.count}")
    if beam_profile is not None and abs(beam_profile.span_length - spans.length) > 1e-9:
        raise InputError(f"the beam profile's span length {beam_profile.span_length:g} m is not the spans' "
                         f"{spans.length:g} m")
    modes = dict(MODES if modes is None else modes)
    V = float(speed_kmh) / 3.6
    period_steps = int(math.ceil(spans.length / V / dt))
    dt = spans.length / V / period_steps
    vertical = ZeroProfile() if beam_profile is None else beam_profile
    inputs = TrackInput(system, vertical, ZeroProfile(), V, lead_in=2.0)
    # the lead contact to 1 m before the last span's end: the last joint (level track beyond) is not a period's
    length = -inputs.s0 - inputs.x.max() + spans.count * spans.length - LAST_JOINT_CLEARANCE
    n = int(math.floor(length / V / dt))
    behind = inputs.x.max() - inputs.x.min()
    if n * dt * V - behind - 2.0 - inputs.lead_in < 3 * spans.length:
        raise InputError("too few spans for the whole train to run three periods on them")
    cars = cars_of(system)
    rows = []
    for label, use in (("flexible", modes), ("rigid", {})):
        if label == "rigid" and not rigid:
            continue
        run = simulate_on_beam(system, inputs, spans, use, n * dt, dt)
        last = slice(len(run.car.t) - period_steps, len(run.car.t))
        before = slice(len(run.car.t) - 2 * period_steps, len(run.car.t) - period_steps)
        for car, model, _ in cars:
            floor = floor_rows(system, car)
            acc = {key: run.car.a @ r for key, r in floor.items()}
            az = np.stack([a for (x, axis), a in acc.items() if axis == "z"])
            scale = np.abs(az[:, last]).max()
            comfort = en12299_nmv_periodic(acc[(0.0, "x")][last], acc[(0.0, "y")][last], acc[(0.0, "z")][last], dt)
            a_b = model.bodies.at["front", "x"]
            bogies = max(en12299_nmv_periodic(*(acc[(x, axis)][last] for axis in "xyz"), dt)["N_MV"]
                         for x in (a_b, -a_b))
            mine = car_contacts(system, inputs, car)
            e = system.elements.iloc[inputs.index[mine]].reset_index(drop=True)
            sign = compression_sign(e)
            Q = -run.tension[:, mine] * sign
            static = -np.asarray(system.static_tension, float)[inputs.index[mine]] * sign
            ind = indices_from_forces(e, static, Q[last], run.car.t[last], dt, nonlinear=False)
            rows.append({"speed_kmh": float(speed_kmh), "car": car, "beam": label, "period_s": period_steps * dt,
                         "N_MV": comfort["N_MV"], "N_MV over the bogies": bogies,
                         "a_zP95 [m/s2]": comfort["a_zP95"],
                         "a_xP95 [m/s2]": comfort["a_xP95"], "b_v [m/s2]": np.abs(az[:, last]).max(),
                         "periodicity": (np.abs(az[:, last] - az[:, before]).max() / scale) if scale > 0 else 0.0,
                         "unloading ratio": ind.contacts["unloading_ratio"].max(),
                         "least lift-off margin": ind.contacts["lift_off_margin"].min()})
    return pd.DataFrame(rows)


def parked_beam_mode(system, spans: Spans, front: float, modes=None) -> dict:
    """The first vertical beam mode of the span under a car or train standing with its front
    contact at ``front`` (m on the spans): its frequency (Hz) and damping ratio from the
    coupled state-space eigenvalues (the mode with most of its modal displacement in span
    1's first vertical mode), beside the bare span's, and the largest car-body and bogie
    bounce in that mode per span 1's mid-span displacement."""
    import scipy.linalg
    from monorail_model.integration.bridge import parked_matrices
    modes = dict(MODES if modes is None else modes)
    M, C, K, slices = parked_matrices(system, spans, modes, front)
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam, vec = scipy.linalg.eig(A)
    first = slices["vertical"].start                     # span 1's first vertical mode
    share = np.abs(vec[first]) / np.abs(vec[:n]).max(axis=0)
    pick = np.flatnonzero(lam.imag > 0)
    j = pick[np.argmax(share[pick])]
    bare = spans.frequencies("vertical", 1)[0]
    shape = vec[:n, j]
    start, m = slices["vertical"].start, modes["vertical"]          # span 1's vertical modes come first
    midspan = abs(shape[start:start + m] @ np.sin(np.arange(1, m + 1) * np.pi / 2))
    bounce = {body: max(abs(shape[15 * i + 5 * k + 1]) for i in range(len(cars_of(system))))
              for k, body in enumerate(("car", "front", "rear"))}
    return {"frequency_hz": float(abs(lam[j]) / (2 * math.pi)), "damping_ratio": float(-lam[j].real / abs(lam[j])),
            "bare_frequency_hz": float(bare / (2 * math.pi)), "bare_damping_ratio": spans.zeta,
            "share": float(share[j]), "car_body_bounce_per_midspan": float(bounce["car"] / midspan),
            "bogie_bounce_per_midspan": float(max(bounce["front"], bounce["rear"]) / midspan)}


def moving_force_amplification(system, spans: Spans, speeds_kmh, modes: int = 6, dt: float = 1e-3) -> np.ndarray:
    """The dynamic amplification of one span's mid-span deflection (largest over the crawl
    limit) when the car's or train's running tyres cross it as constant forces, their static
    loads, at each speed (km/h): no car dynamics. Each vertical mode's Newmark
    average-acceleration recursion from rest is the trapezoidal rule, i.e. the bilinear
    transform of 1 / (m (s^2 + 2 zeta omega s + omega^2)), run as a digital filter."""
    import scipy.signal
    L = spans.length
    e = system.elements
    tyres = (e["type"] == "running_tyre").to_numpy()
    x = e["x"].to_numpy(float)[tyres]
    P = -np.asarray(system.static_tension, float)[tyres]
    omega = spans.frequencies("vertical", modes)
    m = spans.modal_mass("vertical")
    j = np.arange(1, modes + 1)
    static = static_midspan(system, spans)
    filters = [scipy.signal.bilinear([1.0 / m], [1.0, 2 * spans.zeta * w, w**2], fs=1.0 / dt) for w in omega]
    out = []
    for v_kmh in np.atleast_1d(speeds_kmh):
        V = float(v_kmh) / 3.6
        t = np.arange(0.0, (L + x.max() - x.min()) / V + 2.0, dt)
        force = np.zeros((t.size, modes))
        for xk, Pk in zip(x, P):                 # each tyre over the times it is on the span, 0 <= xi <= L
            xi = V * t + xk - x.max()
            on = np.flatnonzero((xi >= 0) & (xi <= L))
            if on.size:
                window = slice(on[0], on[-1] + 1)
                force[window] -= Pk * np.sin(np.pi * j * xi[window, None] / L)
        mid = np.zeros(t.size)
        for jj, (b, a) in enumerate(filters):
            mid += scipy.signal.lfilter(b, a, force[:, jj]) * np.sin(j[jj] * np.pi / 2)
        out.append(-mid.min() / static)
    return np.array(out)


def without_damping(system, kind: str):
    """The car or train with one kind of damper removed: "air springs", or "contacts" (the
    tyres' and wheels'), from C and from the element table alike."""
    import dataclasses
    e = system.elements
    if kind == "air springs":
        pick = (e["type"] == "air_spring").to_numpy()
    elif kind == "contacts":
        pick = (e["body_b"] == "track").to_numpy()
    else:
        raise InputError(f"kind = {kind!r}: 'air springs' or 'contacts'")
    rows, c = system.rows[pick], e["c"].to_numpy(float)[pick]
    return dataclasses.replace(system, C=system.C - rows.T @ (c[:, None] * rows),
                               elements=e.assign(c=np.where(pick, 0.0, e["c"])))


def comfort_deflection_limits(system, section, span_length: float, speeds_kmh, scales=(0.25, 0.5, 1.0, 2.0, 4.0),
                              spans: int = 3, modes=None) -> pd.DataFrame:
    """The span ratio L/delta (delta: the static mid-span deflection of the crawl limit) at
    which the largest floor b_v over every car reaches each of COMFORT_LEVELS, per speed
    (km/h): smooth spans with the beam's modulus scaled by ``scales`` (section and mass
    kept), interpolated log-log; NaN where a level lies outside the runs' b_v. Raises if b_v
    does not fall as the beam stiffens."""
    from monorail_model.track.beam import BeamSection
    bv, ratio = [], []
    for s in scales:
        scaled = Spans(BeamSection(section.width, section.height, E=section.E * s, nu=section.nu, rho=section.rho),
                       span_length, count=spans)
        sweep = bridge_sweep(system, scaled, speeds_kmh, modes=modes, rigid=False)
        bv.append(sweep[[c for c in sweep.columns if c.startswith("floor b_v")]].max(axis=1).to_numpy())
        ratio.append(span_length / static_midspan(system, scaled))
    bv, ratio = np.array(bv), np.array(ratio)
    rows = []
    for j, v in enumerate(np.atleast_1d(speeds_kmh)):
        order = np.argsort(bv[:, j])
        if not ((np.diff(bv[order, j]) > 0).all() and (np.diff(ratio[order]) < 0).all()):
            raise InputError(f"at {v:g} km/h the floor's b_v does not fall as the beam stiffens: no single limit")
        row = {"speed [km/h]": float(v)}
        for word, level in COMFORT_LEVELS.items():
            inside = bv[order, j].min() <= level <= bv[order, j].max()
            row[f"L/delta for b_v = {level:g} m/s^2 ({word})"] = float(np.exp(np.interp(
                np.log(level), np.log(bv[order, j]), np.log(ratio[order])))) if inside else np.nan
        rows.append(row)
    table = pd.DataFrame(rows)
    table.attrs.update(scales=tuple(scales), ratios=ratio, softest=float(ratio.min()))
    return table
