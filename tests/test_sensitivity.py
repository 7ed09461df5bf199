"""The sensitivity study: its ranges file, the tied quantities, one evaluation against the
single-model routes, Sobol indices against closed forms, and the command."""
import numpy as np
import pandas as pd
import pytest
import yaml

import monorail_model as mm
from monorail_model.analysis.static import roll_stability_margin
from monorail_model.reporting.cli import main
from monorail_model.studies import sensitivity as S
from monorail_model.studies.maps_design import random_response, tyre_ratio
from monorail_model.track.monorail import load_track
from monorail_model.vehicle.loader import read_yaml
from monorail_model.vehicle.variants import build_variants

from conftest import REFERENCE, ROOT

RANGES_FILE = ROOT / "data/vehicles/reference.ranges.yaml"
#: assumed values the study does not sample, and why (checked below: they change no output)
NO_EFFECT = {"outline.beam_height": "drawings only"}


@pytest.fixture(scope="module")
def ranges():
    return S.load_ranges(RANGES_FILE, REFERENCE)


def assumed_keys(vehicle):
    """Every numeric vehicle key whose provenance group (longest prefix) says 'assumed'."""
    groups = read_yaml(ROOT / "data/vehicles/reference.provenance.yaml")["groups"]
    out = []

    def walk(node, path):
        for k, v in node.items():
            key = f"{path}.{k}" if path else k
            if isinstance(v, dict):
                walk(v, key)
            elif isinstance(v, (int, float)) and not isinstance(v, bool):
                prefix = max((g for g in groups if key == g or key.startswith(g + ".")), key=len, default=None)
                if prefix and "assumed" in groups[prefix]["status"]:
                    out.append(key)
    walk(vehicle.data, "")
    return out


def test_every_assumed_value_has_a_range_or_a_tie(ranges):
    """Each assumed value of the provenance file is sampled, directly or through a tied
    quantity, except those that change nothing the study computes."""
    vehicle = mm.load_vehicle(REFERENCE)
    set_keys = set(ranges.names) | {k for q in ranges.names for k in S.TIES.get(q, ())}
    missing = [k for k in assumed_keys(vehicle) if k not in set_keys and k not in NO_EFFECT]
    assert not missing, missing
    base = S.outputs(build_variants(vehicle, {}, "AW2", True, 60 / 3.6), 60 / 3.6, S.frequency_grid(60 / 3.6, load_track(ROOT / S.TRACK_FILE)),
                     load_track(ROOT / S.TRACK_FILE), {"vertical": np.ones(1), "lateral": np.ones(1)}, np.array([1.2]))
    for key in NO_EFFECT:
        changed = build_variants(vehicle, {key: [2.0]}, "AW2", True, 60 / 3.6)
        other = S.outputs(changed, 60 / 3.6, S.frequency_grid(60 / 3.6, load_track(ROOT / S.TRACK_FILE)),
                          load_track(ROOT / S.TRACK_FILE), {"vertical": np.ones(1), "lateral": np.ones(1)}, np.array([1.2]))
        assert all(np.array_equal(base[k], other[k]) for k in base), key


def test_the_references_reproduce_the_reference_car(ranges):
    """The quantities at their references give reference.yaml's values: exactly, or for the
    inertias (uniform boxes of the stated sizes) to the file's rounding, 0.05 %."""
    vehicle = mm.load_vehicle(REFERENCE)
    values = S.vehicle_values(vehicle, {q.name: np.array([q.reference]) for q in ranges.quantities})
    for key, v in values.items():
        node = vehicle.data
        for part in key.split("."):
            node = node[part]
        tol = 5e-4 if "inertia" in key else 1e-12
        assert v[0] == pytest.approx(node, rel=tol, abs=1e-12), key


def test_one_evaluation_equals_the_single_model_routes():
    """The batched evaluation of the reference car equals, to round-off, the package's
    single-model functions: N_MV and the tyre loads from random_response on the monorail
    track, the load factor from roll_stability_margin, the lowest mode from state_modes."""
    V = 60 / 3.6
    track = load_track(ROOT / S.TRACK_FILE)
    f = S.frequency_grid(V, track)
    out = S.outputs(build_variants(REFERENCE, {}, "AW2", True, V), V, f, track,
                    {"vertical": np.ones(1), "lateral": np.ones(1)}, np.array([1.2]))
    model = mm.build_model(REFERENCE, "AW2", speed=V)
    rr = random_response(model, V, track, frequencies=f)
    assert out["n_mv"][0] == pytest.approx(rr["floor"]["N_MV (PSD estimate)"].max(), rel=1e-10)
    tyres = rr["tyre_rms_N"]
    assert out["unloading"][0] == pytest.approx(3 * tyre_ratio(model, tyres.index, tyres.to_numpy()), rel=1e-10)
    assert out["load_factor"][0] == pytest.approx(
        roll_stability_margin(mm.build_model(REFERENCE, "AW2"))["load_factor"], rel=1e-10)
    modes = mm.modal_analysis(mm.build_model(REFERENCE, "AW2"))          # without side slip
    phi = modes.mode_shapes[:, 0]
    assert out["f1"][0] == pytest.approx(modes.frequencies_hz[0], rel=1e-9)
    assert out["decay1"][0] == pytest.approx(phi @ model.at_speed(None).C @ phi / (2 * phi @ model.M @ phi), rel=1e-9)
    # the guide wheels' margin: (Q0 - 3 sigma) / Q0 of the least-loaded guide wheel
    assert 0 < out["lift_off_margin"][0] < 1


def test_sobol_indices_of_a_linear_function_are_its_variance_shares(ranges):
    """For Y = 3 u_0 + u_1 (uniform u) S_1 = S_T = 9/10 and 1/10, the others 0: SALib's
    estimates through the package's sampling and analysis, within their confidence."""
    X = S.sobol_samples(ranges, 1024)
    idx = S.sobol_indices(ranges, {"y": 3 * X[:, 0] + X[:, 1]}).set_index("quantity")
    for name, exact in ((ranges.names[0], 0.9), (ranges.names[1], 0.1), (ranges.names[2], 0.0)):
        for col in ("S1", "ST"):
            assert abs(idx.at[name, col] - exact) <= max(idx.at[name, f"{col}_conf"], 1e-3), (name, col)
    half = S.sobol_samples(ranges, 512)
    assert np.array_equal(half, X[:len(half)])          # N/2's samples are the first half of N's


def test_the_paired_gaps_tell_a_tie_from_a_gap(ranges):
    """For Y = 2 u_0 + 2 u_1 + u_2 + u_3 the first two total-order indices are equal (4/10
    each, a tie no N orders) and the next ones 1/10 each: the paired bootstrap must call the
    first pair not ordered and the gap from rank 2 to 3 ordered; its half-width equals a
    direct paired bootstrap of Jansen's estimator on the same resamples' spread (within the
    bootstrap's own scatter) and is at most the two indices' half-widths summed (what an
    unpaired overlap test would take). The N to order a tie is huge."""
    X = S.sobol_samples(ranges, 1024)
    y = 2 * X[:, 0] + 2 * X[:, 1] + X[:, 2] + X[:, 3]
    gaps = S.ranking_gaps(ranges, {"y": y}, k=4).set_index(["rank", "other rank"])
    names = ranges.names
    assert {gaps.at[(1, 2), "quantity"], gaps.at[(1, 2), "other"]} == {names[0], names[1]}
    assert not gaps.at[(1, 2), "ordered"] and gaps.at[(1, 2), "N to order"] > 1e5
    assert gaps.at[(2, 3), "ordered"] and abs(gaps.at[(2, 3), "ST difference"] - 0.3) < 0.05
    d = len(names)
    Y = ((y - y.mean()) / y.std()).reshape(-1, d + 2)
    A, B, AB = Y[:, 0], Y[:, -1], Y[:, 1:-1]
    rng = np.random.default_rng(7)
    diffs = []
    for _ in range(400):
        r = rng.integers(0, len(A), len(A))
        var = np.var(np.r_[A[r], B[r]])
        diffs.append(0.5 * np.mean((A[r] - AB[r, 0]) ** 2 - (A[r] - AB[r, 1]) ** 2) / var)
    direct = 1.959964 * np.std(diffs, ddof=1)
    assert 0.6 < gaps.at[(1, 2), "its 95 % half-width"] / direct < 1.5
    idx = S.sobol_indices(ranges, {"y": y}).set_index("quantity")
    assert gaps.at[(1, 2), "its 95 % half-width"] <= idx.at[names[0], "ST_conf"] + idx.at[names[1], "ST_conf"]


def test_a_small_study_is_deterministic_and_complete(ranges):
    a = S.sobol_study(ranges, 8)
    b = S.sobol_study(ranges, 8)
    assert a.evaluations == 8 * (len(ranges.quantities) + 2)
    pd.testing.assert_frame_equal(a.indices, b.indices)
    assert set(a.convergence["output"]) == set(S.OUTPUTS) and a.bands["samples"].eq(8).all() and "zeta1" in set(a.bands["output"])
    assert 0.0 <= a.unstable <= 1.0


def test_bad_ranges_files_name_the_file_key_and_value(tmp_path):
    good = yaml.safe_load(RANGES_FILE.read_text())
    cases = [("quantities.bogie.mass.distribution", "normal", "distribution = 'normal'"),
             ("quantities.bogie.mass.bounds", [3000.0, 2000.0], "low < high"),
             ("quantities.bogie.mass.reference", 5000.0, "reference = 5000.0 must be a number within"),
             ("quantities.bogie.mass.rationale", " ", "rationale must say"),
             ("load_case", "AW7", "load_case = 'AW7'")]
    for path, value, message in cases:
        data = yaml.safe_load(RANGES_FILE.read_text())
        parts = path.split(".")
        target = data["quantities"][".".join(parts[1:-1])] if parts[0] == "quantities" else data
        target[parts[-1]] = value
        f = tmp_path / "ranges.yaml"
        f.write_text(yaml.safe_dump(data))
        with pytest.raises(mm.InputError, match=message) as err:
            S.load_ranges(f, REFERENCE)
        assert str(f) in str(err.value)
    data = dict(good, quantities={"suspension.air_spring.softness": good["quantities"]["bogie.mass"]})
    f = tmp_path / "unknown.yaml"
    f.write_text(yaml.safe_dump(data))
    with pytest.raises(mm.InputError, match="quantities.suspension.air_spring.softness: not a numeric vehicle key"):
        S.load_ranges(f, REFERENCE)


def test_the_command_writes_its_files(tmp_path, capsys):
    out = tmp_path / "sens"
    assert main(["sensitivity", "--samples", "8", "--trajectories", "2", "--out", str(out), "--quiet"]) == 0
    for name in ("sobol.csv", "sobol_half.csv", "ranking_gaps.csv", "convergence.csv", "bands.csv", "morris.csv", "study.csv",
                 "sensitivity.txt",
                 "sobol.png", "morris.png"):
        assert (out / name).stat().st_size > 0, name
    assert "statically unstable samples" in capsys.readouterr().out
    assert main(["sensitivity", "--samples", "100", "--out", str(out), "--quiet"]) == 2
    assert "must be a power of two" in capsys.readouterr().err


def test_the_curve_study_evaluates_the_allowed_speed_as_curve_limits_does(ranges):
    """One sample of the second study at the reference values is the reference car's allowed
    speed on the 100 m curve (curve_limits.allowed_speed, the committed data/curve_limits.csv's
    value); a curve on which no speed is allowed counts as 0 km/h."""
    from monorail_model.studies.curve_limits import allowed_speed
    vehicle = mm.load_vehicle(REFERENCE)
    sub = S.Ranges(tuple(q for q in ranges.quantities if q.group == "vehicle"), "AW2", ranges.source)
    speed = S.curve_chunk(sub.reference_unit()[None], sub, vehicle, S.CURVE_RADIUS, 0.0)["allowed_speed"][0]
    exact = allowed_speed(mm.build_model(vehicle, "AW2"), S.CURVE_RADIUS, 0.0)["allowed_speed_kmh"]
    assert speed == pytest.approx(exact, abs=0.05)          # the inertias' rounding, within the 0.03 km/h bisection
    limits = pd.read_csv(ROOT / "data/curve_limits.csv")
    row = limits[(limits.radius_m == 100.0) & (limits.cant_deg == 0.0) & (limits.load_case == "AW2")].iloc[0]
    assert exact == pytest.approx(row["allowed_speed_kmh"], abs=1e-9)
    assert S.curve_chunk(sub.reference_unit()[None], sub, vehicle, S.CURVE_RADIUS, 6.0)["allowed_speed"][0] == 0.0
