"""Trains of cars (vehicle/train.py) and their runs over flexible beams (studies/bridge_study.py):
the train file's validation; one car is the car exactly; the couplers' matrices against their
rows; a train of uncoupled cars is the cars run one by one; the crawl limit, the deck
acceleration's frequency cut-off and the periodic steady state against closed forms."""

import math

import numpy as np
import pytest

from monorail_model.analysis.comfort import en12299_nmv, en12299_nmv_periodic
from monorail_model.integration.bridge import simulate_on_beam
from monorail_model.studies import bridge_study as bs
from monorail_model.track.beam import BeamSection, Spans
from monorail_model.track.inputs import SineProfile, TrackInput, ZeroProfile
from monorail_model.vehicle.loader import InputError
from monorail_model.vehicle.model import build_model
from monorail_model.vehicle.train import DEFAULT_FILE, build_train, load_train

from conftest import REFERENCE

MODES = {"vertical": 3, "lateral": 2, "torsion": 2}


@pytest.fixture(scope="module")
def spec():
    return load_train(DEFAULT_FILE)


def test_the_reference_train_file_is_valid_and_every_value_has_provenance(spec):
    assert spec["cars"] == 4 and spec.vehicle_path.exists()
    for key in ("car_spacing", "cars", "coupler.height", "coupler"):
        assert spec.provenance[key]["rationale"]


@pytest.mark.parametrize("change, words", [
    (("cars", 7), "cars = 7"),
    (("cars", 2.5), "whole number"),
    (("car_spacing", "11.7"), "car_spacing"),
    (("coupler", {"height": 0.9}), "missing key coupler.lateral_stiffness"),
    (("provenance", {}), "no entry for"),
    (("extra", 1), "unknown key extra"),
])
def test_a_bad_train_file_is_refused_naming_the_file_key_and_value(spec, tmp_path, change, words):
    import yaml
    data = dict(spec.data, provenance=spec.provenance, vehicle=str(spec.vehicle_path))
    data[change[0]] = change[1]
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(InputError, match="bad.yaml") as info:
        build_train(path)
    assert words in str(info.value)


def test_a_spacing_shorter_than_the_car_is_refused(spec):
    data = dict(spec.data, provenance=spec.provenance, vehicle=str(spec.vehicle_path), car_spacing=10.0)
    with pytest.raises(InputError, match="body_length"):
        build_train(data)


def test_one_car_is_the_car_exactly():
    car = build_model(REFERENCE, "AW2")
    train = build_train(load_case="AW2", cars=1)
    for key in ("M", "C", "K", "rows", "static_tension"):
        assert np.array_equal(getattr(train, key), getattr(car, key))
    assert train.coupler_rows.shape == (0, 15)


def test_one_car_train_on_the_beam_is_the_single_car_bit_for_bit():
    """The one-car train over flexible spans is part 1's single-car run, bit for bit."""
    car = build_model(REFERENCE, "AW2")
    train = build_train(load_case="AW2", cars=1)
    spans = Spans(BeamSection.of_vehicle(car.vehicle), 28.0, count=2)
    runs = [simulate_on_beam(m, TrackInput(m, SineProfile(0.004, 12.0), SineProfile(0.002, 9.0), 15.0, lead_in=2.0),
                             spans, MODES, 5.0, 1e-3) for m in (car, train)]
    assert np.array_equal(runs[0].car.x, runs[1].car.x)
    assert np.array_equal(runs[0].tension, runs[1].tension)


def test_couplers_add_k_rows_rows_transposed_and_join_the_cars_ends(spec):
    """K and C of the train less the cars' blocks are sum k a a^T over the coupler rows; a
    coupler row is the relative lateral or vertical displacement of the two heads: a rigid
    sway of the whole train, or equal bounce, leaves it unstretched, and car 1's yaw by psi
    moves its rear head by -psi d / 2."""
    train = build_train(load_case="AW0", cars=3)
    blocks = np.zeros_like(train.K)
    for i in range(3):
        b = train.block(i + 1)
        blocks[b, b] = train.cars[0].K
    c = spec["coupler"]
    k = np.array([c["lateral_stiffness"], c["vertical_stiffness"]] * 2)
    assert np.allclose(train.K - blocks, train.coupler_rows.T @ (k[:, None] * train.coupler_rows), rtol=0, atol=1e-6)
    sway = np.tile(np.eye(15)[0], 3)                     # every car body sways 1 m
    bounce = np.tile(np.eye(15)[1], 3)
    assert np.allclose(train.coupler_rows @ sway, 0) and np.allclose(train.coupler_rows @ bounce, 0)
    yaw = np.zeros(45)
    yaw[4] = 1e-3                                        # car 1's body yaws by 1 mrad
    assert train.coupler_rows[0] @ yaw == pytest.approx(-1e-3 * train.spacing / 2)


def test_uncoupled_cars_run_as_the_cars_one_by_one(spec):
    """With the couplers removed, each car of a two-car train on the flexible beam still
    feels the other (through the beam), but on a rigid beam each runs as the single car
    delayed by the spacing: car 2's coordinates are car 1's d / V later."""
    data = dict(spec.data, provenance=spec.provenance, vehicle=str(spec.vehicle_path))
    data["coupler"] = {k: (v if k == "height" else 0.0) for k, v in spec["coupler"].items()}
    data["car_spacing"] = 12.0
    train = build_train(data, "AW0", cars=2)
    V, dt = 12.0, 1e-3                                      # d / V = 1 s: 1000 steps
    track = TrackInput(train, SineProfile(0.004, 12.0), SineProfile(0.002, 9.0), V, lead_in=2.0)
    spans = Spans(BeamSection.of_vehicle(train.vehicle), 28.0, count=2)
    run = simulate_on_beam(train, track, spans, {}, 4.0, dt)
    x1, x2 = run.car.x[:, :15], run.car.x[:, 15:]
    assert np.abs(x2[1000:] - x1[:-1000]).max() <= 1e-9 * np.abs(x1).max()


def test_the_crawl_limit_is_the_point_load_formula():
    """One car's largest static mid-span deflection is the car centred on the span, four axle
    loads W/4 at +-a +-b: P b x (L^2 - b^2 - x^2) / (6 EI L) summed."""
    car = build_model(REFERENCE, "AW2")
    spans = Spans(BeamSection.of_vehicle(car.vehicle), 28.0)
    L, EI = 28.0, spans.section.bending_stiffness("vertical")
    a, b = car.bodies.at["front", "x"], car.vehicle["geometry"]["axle_half_wheelbase"]
    P = car.total_weight() / 4

    def point(xi):
        beta = min(xi, L - xi)
        return P * beta * (L / 2) * (L**2 - beta**2 - L**2 / 4) / (6 * EI * L)
    closed = sum(point(L / 2 + i * a + j * b) for i in (-1, 1) for j in (-1, 1))
    assert bs.static_midspan(car, spans) == pytest.approx(closed, rel=1e-6)
    train = build_train(load_case="AW2", cars=4)
    assert bs.static_midspan(train, spans) > closed


def test_deck_acceleration_counts_the_modes_up_to_the_cut_off():
    """EN 1990 A2's cut-off max(30 Hz, 1.5 f1, f3) is 30 Hz for the 28 m span (f3 = 27.7
    Hz), so three of six vertical modes count; the cut-off follows f3 on a shorter span."""
    section = BeamSection(0.8, 1.4)
    spans = Spans(section, 28.0)
    f = spans.frequencies("vertical", 4) / (2 * math.pi)
    assert bs.deck_cutoff_hz(spans) == 30.0 and f[2] < 30.0 < f[3]
    short = Spans(section, 20.0)
    assert bs.deck_cutoff_hz(short) == pytest.approx(short.frequencies("vertical", 3)[2] / (2 * math.pi))

    class Fake:
        pass
    run = Fake()
    run.spans = spans
    qa = np.zeros((1, 1, 6))
    qa[0, 0, :] = 1.0                                    # every mode at 1 m/s^2
    run.modal_acceleration = {"vertical": qa}
    xi = np.arange(1, 16) / 16
    expected = np.abs(np.sin(np.pi * np.outer([1, 2, 3], xi)).sum(axis=0)).max()
    assert bs.deck_acceleration(run)[0, 0] == pytest.approx(expected)


def test_the_periodic_n_mv_is_the_five_minute_record_of_the_repeated_period():
    """N_MV of one period repeated (the weighting applied to the period, read cyclically)
    equals the route it replaces, a 330 s record of the period repeated, weighted whole, with
    the first 30 s dropped; and en12299_nmv of that record, whose weighting starts cold."""
    dt, T = 1e-3, 1.6
    t = np.arange(int(T / dt)) * dt
    az = 0.3 * np.sin(2 * np.pi * t / T * 2) + 0.1 * np.sin(2 * np.pi * t / T * 7)
    ax = 0.05 * np.cos(2 * np.pi * t / T)
    ay = np.zeros_like(t)
    periodic = en12299_nmv_periodic(ax, ay, az, dt)
    reps = int(math.ceil(330 / T))
    long = [np.tile(s, reps) for s in (ax, ay, az)]
    skip = int(30 / dt)
    from monorail_model.analysis.comfort import weighted_signal
    import monorail_model.analysis.comfort as comfort
    rms = []
    for axis, sig in zip("xyz", long):
        aw = weighted_signal(sig, dt, comfort.EN12299_WEIGHTINGS[axis])[skip:skip + 300000]
        rms.append(np.percentile(np.sqrt(np.mean(aw.reshape(60, 5000) ** 2, axis=1)), 95))
    assert periodic["N_MV"] == pytest.approx(6 * np.sqrt(np.sum(np.square(rms))), rel=1e-12)
    steady = en12299_nmv(*(s[skip:skip + 300000] for s in long), dt)
    assert periodic["N_MV"] == pytest.approx(steady["N_MV"], rel=0.02)   # its own filter start: close


def test_the_periodic_steady_state_repeats_span_by_span():
    """Over 20 spans the one-car run's floor acceleration repeats from span to span (the last
    two periods agree to 1e-3 of their peak), and on a smooth rigid beam nothing moves."""
    car = build_model(REFERENCE, "AW2")
    spans = Spans(BeamSection.of_vehicle(car.vehicle), 28.0, count=20)
    table = bs.periodic_run(car, spans, 80.0, modes={"vertical": 3})
    flexible = table[table.beam == "flexible"].iloc[0]
    assert flexible["periodicity"] < 1e-3 and flexible["N_MV"] > 0
    assert table[table.beam == "rigid"].iloc[0]["N_MV"] == 0.0
    with pytest.raises(InputError, match="20 identical spans"):
        bs.periodic_run(car, Spans(spans.section, 28.0, count=5), 80.0)


def test_resonance_speeds_are_the_closed_forms():
    train = build_train(load_case="AW2", cars=4)
    spans = Spans(BeamSection.of_vehicle(train.vehicle), 28.0)
    table = bs.resonance_speeds(train, spans, top_kmh=200.0)
    fb = spans.frequencies("vertical", 1)[0] / (2 * math.pi)
    spacing = table[table.excitation.str.startswith("car spacing")]
    assert np.allclose(spacing["speed_kmh"], 3.6 * fb * train.spacing / spacing["k"])
    car = bs.car_frequencies(train.cars[0])
    bounce = table[table.excitation.str.contains("bounce")]
    assert np.allclose(bounce["speed_kmh"], 3.6 * car["bounce"] * 28.0 / bounce["k"])


def test_the_parked_coupling_carries_the_static_loads_onto_the_span():
    """The parked matrices' signs: the static tyre and wheel loads applied to the beam's
    modes of the coupled K, K q = [0; Psi^T f0], deflect the span at mid-span as the point-
    load formula for the car centred (within the car's own redistribution and 8 modes'
    truncation, 1 %), and the bare span with no train has its own frequency and damping."""
    from monorail_model.integration.bridge import _Beam, parked_matrices
    car = build_model(REFERENCE, "AW2")
    spans = Spans(BeamSection.of_vehicle(car.vehicle), 28.0)
    e = car.elements[car.elements.body_b == "track"]
    front = 14.0 + (e["x"].max() - e["x"].min()) / 2
    modes = {"vertical": 8}
    M, C, K, slices = parked_matrices(car, spans, modes, front)
    assert np.allclose(K, K.T, rtol=0, atol=1e-6 * np.abs(K).max()) and np.allclose(C, C.T)
    contacts = np.flatnonzero(car.elements.body_b.eq("track").to_numpy())
    vertical = (e["axis"] == "z").to_numpy()
    beam = _Beam(spans, {"vertical": 8, "lateral": 0, "torsion": 0}, vertical, e["y"].to_numpy(float))
    psi, _ = beam.shapes(front + e["x"].to_numpy(float) - e["x"].max())
    F = np.zeros(len(K))
    F[slices["vertical"]] = psi.T @ car.static_tension[contacts]
    q = np.linalg.solve(K, F)[slices["vertical"]]
    midspan = -q @ np.sin(np.arange(1, 9) * np.pi / 2)
    assert midspan == pytest.approx(bs.static_midspan(car, spans), rel=0.01)
    mode = bs.parked_beam_mode(car, spans, -50.0)           # the car far off the span
    assert mode["frequency_hz"] == pytest.approx(mode["bare_frequency_hz"], rel=1e-9)
    assert mode["damping_ratio"] == pytest.approx(0.01, rel=1e-6)
    assert mode["bogie_bounce_per_midspan"] < 1e-9 and mode["car_body_bounce_per_midspan"] < 1e-9   # uncoupled


def test_the_moving_force_filter_is_the_modal_newmark_recursion():
    """One constant force crossing a span: the bilinear-transform filter of
    moving_force_amplification gives the same largest mid-span deflection as ModalNewmark's
    recursion (track.beam.moving_force), to round-off, and its crawl limit is F L^3 / (48 EI)."""
    import pandas as pd
    from monorail_model.track.beam import moving_force

    class OneLoad:
        elements = pd.DataFrame({"type": ["running_tyre"], "x": [0.0]})
        static_tension = np.array([-100e3])
    spans = Spans(BeamSection(0.8, 1.4), 28.0)
    EI = spans.section.bending_stiffness("vertical")
    assert bs.static_midspan(OneLoad, spans) == pytest.approx(100e3 * 28.0**3 / (48 * EI), rel=1e-9)
    V = 0.1 * 2 * spans.frequencies("vertical", 1)[0] / (2 * math.pi) * 28.0      # alpha = 0.1
    t, w = moving_force(spans, 100e3, V, 1e-3, modes=6)
    daf = bs.moving_force_amplification(OneLoad, spans, [3.6 * V], modes=6)[0]
    assert daf == pytest.approx(w.max() / bs.static_midspan(OneLoad, spans), rel=1e-9)


def test_removing_the_air_springs_damping_is_the_car_assembled_without_it():
    """without_damping('air springs') equals the car assembled with the air springs' c = 0;
    'contacts' zeroes the tyres' and wheels' c in the element table as well as in C."""
    from monorail_model.vehicle.model import assemble
    car = build_model(REFERENCE, "AW2")
    e = car.elements
    air = (e["type"] == "air_spring").to_numpy()
    direct = assemble(car.bodies, e.assign(c=np.where(air, 0.0, e["c"])), car.gravity, geometric_stiffness=True)
    assert np.allclose(bs.without_damping(car, "air springs").C, direct.C, rtol=0, atol=1e-9 * np.abs(car.C).max())
    free = bs.without_damping(car, "contacts")
    assert (free.elements.loc[free.elements.body_b == "track", "c"] == 0).all()
    with pytest.raises(InputError, match="kind"):
        bs.without_damping(car, "tyres")


def test_the_comfort_deflection_limit_reproduces_its_level():
    """The L/delta that comfort_deflection_limits interpolates for b_v = 1.0 m/s^2 (one car,
    100 km/h, moduli x0.5-2) gives, run at the stiffness that has that L/delta, a floor b_v
    of 1.0 m/s^2 within 5 % (log-log interpolation between runs)."""
    car = build_model(REFERENCE, "AW2")
    section = BeamSection.of_vehicle(car.vehicle)
    table = bs.comfort_deflection_limits(car, section, 28.0, [100.0], scales=(0.5, 1.0, 2.0))
    target = table.iloc[0, 1]
    assert np.isfinite(target)
    base = Spans(section, 28.0, count=3)
    scale = target / (28.0 / bs.static_midspan(car, base))        # L/delta grows with the modulus
    spans = Spans(BeamSection(section.width, section.height, E=section.E * scale), 28.0, count=3)
    sweep = bs.bridge_sweep(car, spans, [100.0], rigid=False)
    assert sweep["floor b_v [m/s2], flexible"].iloc[0] == pytest.approx(1.0, rel=0.05)
