"""What the assumptions do: global sensitivity of the reference car's results to its assumed
values (Sobol indices, Morris screening; SALib), and the bands the assumptions leave.

The ranges of the assumed values, with their reasoning, are ``data/vehicles/reference.ranges.yaml``
(:func:`load_ranges`). Where values are tied the underlying quantity is sampled and the vehicle
values follow from it (:func:`vehicle_values`): the car-body and bogie inertias from their boxes
and mass split, the air springs' three stiffnesses from one pressure, a wheel's cornering
stiffness from its coefficient and preload. Samples are drawn on the unit cube and mapped
through each quantity's distribution, so SALib's indices are per quantity.

One model evaluation (:func:`evaluate`, batched over samples, no pandas) builds the complete
model with the tyres' side slip at the study speed (:func:`~monorail_model.vehicle.variants.
build_variants`), its lowest undamped mode (without the side slip) and static load factor,
and from the frequency responses on the
monorail track (:mod:`monorail_model.track.monorail`, its random PSDs times the sampled
levels) EN 12299's N_MV (PSD estimate, the worst floor point), the running tyres' unloading
ratio and the guide wheels' margin to lift-off at a 3-sigma peak. Statically unstable samples
(load factor below 1) are kept and counted; the load factor is an output.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from monorail_model.analysis import comfort
from monorail_model.analysis.frf import FLOOR_X, FLOOR_Y
from monorail_model.track.monorail import load_track
from monorail_model.vehicle.loader import read_yaml, show
from monorail_model.vehicle.model import point_coefficients
from monorail_model.vehicle.schema import InputError, Vehicle, load_vehicle
from monorail_model.vehicle.variants import Variants, build_variants, vehicle_number

RANGES_FILE = Path("data/vehicles/reference.ranges.yaml")
TRACK_FILE = Path("data/tracks/monorail.yaml")
DISTRIBUTIONS = ("uniform", "loguniform")
GROUPS = ("vehicle", "track")
SPEED_KMH = 60.0
PEAK_FACTOR = 3.0          # a Gaussian response's 3-sigma peak
FREQUENCIES = 240          # log-spaced over the track's band at the study speed
CHUNK = 32                 # samples per batched evaluation (CHUNK x FREQUENCIES x 15 x 15 complex: 28 MB)
#: output: (column, label) of the study's results
OUTPUTS = {"f1": "lowest mode's frequency [Hz]",
           "decay1": "lowest mode's decay rate [1/s]",
           "load_factor": "static load factor (stability margin) [-]",
           "n_mv": "EN 12299 N_MV at 60 km/h [-]",
           "unloading": "running-tyre unloading ratio, 3 sigma [-]",
           "lift_off_margin": "guide-wheel margin to lift-off, 3 sigma [-]"}
#: sampled quantities that are not vehicle keys, and the vehicle keys they set
TIES = {
    "bogie.mass": ("bogie.mass", "car_body.mass"),
    "car_body.box_height": ("car_body.roll_inertia", "car_body.pitch_inertia", "car_body.yaw_inertia",
                            "outline.body_height"),
    "car_body.inertia_factor": ("car_body.roll_inertia", "car_body.pitch_inertia", "car_body.yaw_inertia"),
    "bogie.box_length": ("bogie.roll_inertia", "bogie.pitch_inertia", "bogie.yaw_inertia"),
    "bogie.box_width": ("bogie.roll_inertia", "bogie.pitch_inertia", "bogie.yaw_inertia"),
    "bogie.box_height": ("bogie.roll_inertia", "bogie.pitch_inertia", "bogie.yaw_inertia"),
    "bogie.inertia_factor": ("bogie.roll_inertia", "bogie.pitch_inertia", "bogie.yaw_inertia"),
    "guide_wheel.cornering_coefficient": ("suspension.guide_wheel.cornering_stiffness",),
    "stabilizing_wheel.cornering_coefficient": ("suspension.stabilizing_wheel.cornering_stiffness",),
    "air_spring.pressure_factor": tuple(f"suspension.air_spring.{d}_stiffness"
                                        for d in ("vertical", "lateral", "longitudinal")),
    **{f"air_spring.{d}_shape": (f"suspension.air_spring.{d}_stiffness",)
       for d in ("vertical", "lateral", "longitudinal")},
    "track.vertical_level": (),
    "track.lateral_level": (),
}
#: reference box of the car-body and bogie inertias (m; the provenance file's)
CAR_BOX = {"length": 11.2, "width": 3.08, "height": 3.2}
BOGIE_BOX = {"length": 2.4, "width": 1.3, "height": 1.5}


@dataclass(frozen=True)
class Quantity:
    """One sampled quantity: its distribution over [low, high], its reference value."""

    name: str
    group: str
    distribution: str
    low: float
    high: float
    reference: float
    rationale: str

    def value(self, u):
        """The quantity at unit-cube coordinates ``u`` (0..1)."""
        u = np.asarray(u, float)
        if self.distribution == "loguniform":
            return self.low * (self.high / self.low) ** u
        return self.low + u * (self.high - self.low)

    def unit(self, value):
        """The unit-cube coordinate of ``value`` (inverse of :meth:`value`)."""
        v = np.asarray(value, float)
        if self.distribution == "loguniform":
            return np.log(v / self.low) / np.log(self.high / self.low)
        return (v - self.low) / (self.high - self.low)


@dataclass(frozen=True)
class Ranges:
    """The study's quantities (file order), its load case and the file they came from."""

    quantities: tuple
    load_case: str
    source: str

    @property
    def names(self) -> list:
        return [q.name for q in self.quantities]

    def problem(self) -> dict:
        """SALib's problem on the unit cube (one coordinate per quantity)."""
        return {"num_vars": len(self.quantities), "names": self.names, "bounds": [[0.0, 1.0]] * len(self.quantities)}

    def reference_unit(self) -> np.ndarray:
        """The unit-cube point of the reference values."""
        return np.array([q.unit(q.reference) for q in self.quantities])

    def values(self, unit_samples) -> dict:
        """{quantity: values} at unit-cube samples (N x quantities)."""
        u = np.atleast_2d(np.asarray(unit_samples, float))
        return {q.name: q.value(u[:, j]) for j, q in enumerate(self.quantities)}


def load_ranges(path=RANGES_FILE, vehicle=None) -> Ranges:
    """Read and check a ranges file (``yaml.safe_load`` through the package's loader): every
    quantity a vehicle key of ``vehicle`` (default the reference car) or a tie of
    :data:`TIES`, with a known group and distribution, finite bounds low < high (low > 0 for
    loguniform) and its reference inside them; errors name the file, key and value."""
    data = read_yaml(path)
    src = str(path)
    vehicle = load_vehicle(vehicle or "data/vehicles/reference.yaml")
    if not isinstance(data, dict) or not isinstance(data.get("quantities"), dict) or not data["quantities"]:
        raise InputError(f"{src}: needs a mapping 'quantities' of quantity: {{group, distribution, bounds, "
                         f"reference, rationale}}")
    load_case = data.get("load_case", "AW2")
    if load_case not in vehicle["load_cases"]:
        raise InputError(f"{src}: load_case = {show(load_case)} is not one of {', '.join(vehicle['load_cases'])}")
    out = []
    for name, spec in data["quantities"].items():
        where = f"{src}: quantities.{name}"
        if name not in TIES:
            try:
                vehicle_number(vehicle, name)
            except InputError:
                raise InputError(f"{where}: not a numeric vehicle key nor a tied quantity ({', '.join(TIES)})") from None
        if not isinstance(spec, dict):
            raise InputError(f"{where} = {show(spec)} must be a mapping")
        missing = {"group", "distribution", "bounds", "reference", "rationale"} - set(spec)
        if missing:
            raise InputError(f"{where}: missing {', '.join(sorted(missing))}")
        if spec["group"] not in GROUPS:
            raise InputError(f"{where}.group = {show(spec['group'])} (one of {', '.join(GROUPS)})")
        if spec["distribution"] not in DISTRIBUTIONS:
            raise InputError(f"{where}.distribution = {show(spec['distribution'])} (one of {', '.join(DISTRIBUTIONS)})")
        b = spec["bounds"]
        if (not isinstance(b, list) or len(b) != 2 or not all(_finite(v) for v in b) or not b[0] < b[1]):
            raise InputError(f"{where}.bounds = {show(b)} must be [low, high], finite numbers, low < high")
        if spec["distribution"] == "loguniform" and b[0] <= 0:
            raise InputError(f"{where}.bounds = {show(b)}: a loguniform quantity needs low > 0")
        ref = spec["reference"]
        if not _finite(ref) or not b[0] <= ref <= b[1]:
            raise InputError(f"{where}.reference = {show(ref)} must be a number within bounds {show(b)}")
        if not isinstance(spec["rationale"], str) or not spec["rationale"].strip():
            raise InputError(f"{where}.rationale must say where the range comes from")
        out.append(Quantity(name, spec["group"], spec["distribution"], float(b[0]), float(b[1]), float(ref),
                            spec["rationale"].strip()))
    return Ranges(tuple(out), load_case, src)


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def vehicle_values(vehicle: Vehicle, values: dict) -> dict:
    """{vehicle key: N values} from sampled quantities ({name: N values}): direct keys as
    they are, tied quantities through :data:`TIES` (the others at the vehicle's values)."""
    n = len(next(iter(values.values())))
    v = vehicle.data

    def get(name, default):
        return np.broadcast_to(np.asarray(values.get(name, default), float), (n,))
    out = {k: np.asarray(a, float) for k, a in values.items() if k not in TIES}
    total = v["car_body"]["mass"] + 2 * v["bogie"]["mass"]
    m_b = get("bogie.mass", v["bogie"]["mass"])
    m_c = total - 2 * m_b
    if "bogie.mass" in values:
        out["bogie.mass"], out["car_body.mass"] = m_b, m_c
    for body, box, mass, keys in (("car_body", {"length": v["outline"]["body_length"], "width": v["outline"]["body_width"],
                                                "height": get("car_body.box_height", CAR_BOX["height"])}, m_c,
                                   ("car_body.box_height", "car_body.inertia_factor", "bogie.mass")),
                                  ("bogie", {d: get(f"bogie.box_{d}", BOGIE_BOX[d]) for d in BOGIE_BOX}, m_b,
                                   ("bogie.box_length", "bogie.box_width", "bogie.box_height", "bogie.inertia_factor",
                                    "bogie.mass"))):
        if any(k in values for k in keys):
            f = get(f"{body}.inertia_factor", 1.0) * mass / 12
            L, W, H = box["length"], box["width"], box["height"]
            out[f"{body}.roll_inertia"] = f * (W**2 + H**2)
            out[f"{body}.pitch_inertia"] = f * (L**2 + H**2)
            out[f"{body}.yaw_inertia"] = f * (L**2 + W**2)
    if "car_body.box_height" in values:
        out["outline.body_height"] = get("car_body.box_height", CAR_BOX["height"])
    s = v["suspension"]
    for wheel in ("guide_wheel", "stabilizing_wheel"):
        if f"{wheel}.cornering_coefficient" in values:
            preload = get(f"suspension.{wheel}.preload", s[wheel]["preload"])
            out[f"suspension.{wheel}.cornering_stiffness"] = values[f"{wheel}.cornering_coefficient"] * preload
    if any(f"air_spring.{k}" in values for k in ("pressure_factor", "vertical_shape", "lateral_shape",
                                                  "longitudinal_shape")):
        p = get("air_spring.pressure_factor", 1.0)
        for d in ("vertical", "lateral", "longitudinal"):
            out[f"suspension.air_spring.{d}_stiffness"] = p * get(f"air_spring.{d}_shape", 1.0) * \
                s["air_spring"][f"{d}_stiffness"]
    return out


def frequency_grid(speed: float, track, n: int = FREQUENCIES) -> np.ndarray:
    """Log-spaced frequencies (Hz) over the track's spatial band at ``speed`` (m/s)."""
    lo, hi = track.vertical.band
    return np.geomspace(lo * speed, hi * speed, n)


def evaluate(unit_samples, ranges: Ranges, vehicle=None, track=None, speed_kmh: float = SPEED_KMH,
             frequencies=None, progress=None, executor=None, store=None) -> dict:
    """The study's outputs (:data:`OUTPUTS`: {name: N values}) at unit-cube samples (N x
    quantities), in chunks of :data:`CHUNK` run by ``executor``
    (:mod:`~monorail_model.studies.executor`; None: this process) and, given a ``store``
    folder, written there chunk by chunk and read back from it on a resumed run;
    ``progress(n)`` after each chunk of n samples."""
    from monorail_model.studies.executor import ChunkStore, run_chunks
    vehicle = load_vehicle(vehicle or "data/vehicles/reference.yaml")
    track = load_track(TRACK_FILE) if track is None else track
    f = frequency_grid(speed_kmh / 3.6, track) if frequencies is None else np.asarray(frequencies, float)
    u = np.atleast_2d(np.asarray(unit_samples, float))
    starts = range(0, len(u), CHUNK)
    chunks = [(u[i:i + CHUNK], ranges, vehicle, track, speed_kmh, f) for i in starts]
    if store is not None:
        study = {"what": "sensitivity.evaluate", "samples": hashlib.sha256(u.tobytes()).hexdigest(),
                 "inputs": hashlib.sha256(repr((ranges.quantities, ranges.load_case, vehicle.data, track, speed_kmh,
                                                f.tobytes())).encode()).hexdigest(), "chunk": CHUNK}
        store = ChunkStore(store, study, len(chunks))
    parts = run_chunks(evaluate_chunk, chunks, executor, store, progress, [len(c[0]) for c in chunks])
    return {k: np.concatenate([p[k] for p in parts]) if parts else np.array([]) for k in OUTPUTS}


def evaluate_chunk(u, ranges: Ranges, vehicle: Vehicle, track, speed_kmh: float, f) -> dict:
    """The outputs of one chunk of unit-cube samples (a module-level function: a worker
    process or a cluster runs it)."""
    V = speed_kmh / 3.6
    q = ranges.values(u)
    n = len(u)
    levels = {d: q.get(f"track.{d}_level", np.ones(n)) for d in ("vertical", "lateral")}
    variants = build_variants(vehicle, vehicle_values(vehicle, q), ranges.load_case, True, V)
    floor = q.get("outline.floor_height", np.full(n, vehicle["outline"]["floor_height"]))
    return outputs(variants, V, f, track, levels, floor)


def lowest_mode(M, C, K) -> tuple[np.ndarray, np.ndarray]:
    """The lowest undamped mode of each variant (N x 15 x 15, M diagonal, K and C symmetric:
    the car without side slip): its natural frequency sign(w^2) sqrt|w^2| / 2 pi (Hz; negative
    for a statically unstable variant, continuous through the boundary) and its modal decay
    rate phi^T C phi / (2 phi^T M phi) (1/s). The decay rate, not the damping ratio (the decay
    rate over w), is the study's damping: near static instability w -> 0 and the ratio grows
    without bound while the decay rate stays finite."""
    s = 1.0 / np.sqrt(np.diagonal(M, axis1=1, axis2=2))
    w2, v = np.linalg.eigh(s[:, :, None] * K * s[:, None, :])
    v0 = v[:, :, 0]
    decay = 0.5 * np.einsum("ni,nij,nj->n", v0, s[:, :, None] * C * s[:, None, :], v0)
    return np.sign(w2[:, 0]) * np.sqrt(np.abs(w2[:, 0])) / (2 * np.pi), decay


def load_factor(variants: Variants) -> np.ndarray:
    """The factor on gravity and the preloads at which K_m + lambda K_g first loses positive
    definiteness (:func:`~monorail_model.analysis.static.roll_stability_margin`), per variant."""
    mu = np.linalg.eigvals(np.linalg.solve(variants.K_material, -variants.K_geometric)).real.max(axis=1)
    return np.where(mu > 0, 1.0 / np.where(mu > 0, mu, 1.0), np.inf)


def outputs(variants: Variants, speed: float, f, track, levels: dict, floor_height) -> dict:
    """The :data:`OUTPUTS` of N variants at ``speed`` (m/s) on ``track``'s random PSDs times
    ``levels`` {direction: N factors}, floor points at ``floor_height`` (N, m)."""
    n = len(variants)
    w = 2 * np.pi * f
    f1, decay1 = lowest_mode(variants.M, variants.C_no_slip, variants.K_no_slip)
    contact = variants.body_b == "track"
    idx = np.flatnonzero(contact)
    rows = variants.rows[:, idx]                                            # N x contacts x 15
    x = variants.x[:, idx]
    phase = np.exp(1j * w[None, :, None] * x[:, None, :] / speed)          # N x f x contacts
    dyn = variants.k[:, None, idx] + 1j * w[None, :, None] * variants.c[:, None, idx]
    F = np.stack([(dyn * phase * (variants.input[idx] == d)) @ rows for d in ("vertical", "lateral")], -1)
    D = np.empty((n, w.size, 15, 15), complex)                             # K - w^2 M + i w C, M diagonal
    D.real[:] = variants.K[:, None]
    D.imag[:] = w[None, :, None, None] * variants.C[:, None]
    diag = np.arange(15)
    D.real[:, :, diag, diag] -= w[None, :, None] ** 2 * np.diagonal(variants.M, axis1=1, axis2=2)[:, None, :]
    X = np.linalg.solve(D, F).transpose(0, 2, 1, 3).reshape(n, 15, -1)    # N x 15 x (f, direction)
    G = np.stack([levels[d][:, None] * getattr(track, d)(f / speed) / speed for d in ("vertical", "lateral")], -1)

    def psd(H):            # |H|^2 G of H (N x outputs x (f, direction)), directions summed: N x outputs x f
        return (np.abs(H.reshape(H.shape[:2] + G.shape[1:])) ** 2 * G[:, None]).sum(-1)

    # the floor points of frf.floor_points (at each variant's bogie spacing and floor height)
    a, zc = variants.body_x[:, 1], variants.body_z[:, 0]
    factors = np.array([f for _, f in FLOOR_X])
    xs = (a[:, None] * factors)[:, :, None] * np.ones(len(FLOOR_Y))       # N x 3 x 2
    ys = np.broadcast_to(np.array(FLOOR_Y), xs.shape)
    rz = np.broadcast_to((floor_height - zc)[:, None, None], xs.shape)
    w2 = np.repeat(w**2, 2)                                                 # per (f, direction)
    sensed = {}
    for axis in "xyz":
        coeff = point_coefficients(xs, ys, rz, axis).reshape(n, xs[0].size, 5)     # on the car body's 5 DOFs
        acc = -w2 * (coeff @ X[:, :5])
        if axis in "xy":        # gravity through roll (y: + g phi) or pitch (x: - g theta)
            acc = acc + (1.0 if axis == "y" else -1.0) * variants.gravity * X[:, None, 2 if axis == "y" else 3]
        sensed[axis] = psd(acc)
    n_mv = comfort.en12299_nmv_from_psd(sensed, f).max(axis=1)
    # contact forces: -(k + i w c) (a X - input), the input where the contact follows the direction
    follows = np.stack([variants.input[idx] == d for d in ("vertical", "lateral")], -1)     # contacts x 2
    given = (np.transpose(phase, (0, 2, 1))[..., None] * follows[None, :, None, :]).reshape(n, idx.size, -1)
    force = -np.repeat(np.transpose(dyn, (0, 2, 1)), 2, axis=-1) * (rows @ X - given)
    sigma = np.sqrt(np.trapezoid(psd(force), f, axis=-1))                  # N x contacts
    load = variants.normal_load[:, idx]
    types = variants.type[idx]
    tyre, guide = types == "running_tyre", types == "guide_wheel"
    unloading = (PEAK_FACTOR * sigma[:, tyre] / load[:, tyre]).max(axis=1)
    margin = ((load[:, guide] - PEAK_FACTOR * sigma[:, guide]) / load[:, guide]).min(axis=1)
    return {"f1": f1, "decay1": decay1, "load_factor": load_factor(variants), "n_mv": n_mv,
            "unloading": unloading, "lift_off_margin": margin}


SEED = 20261223            # the committed study's seed (samples and bootstrap)
TOP = 5                    # the ranking the convergence criterion compares
MAX_HALF_WIDTH = 0.05      # largest 95 % confidence half-width of a total-order index


def check_samples(n) -> int:
    """Sobol base samples: a power of two >= 8 (Saltelli's scheme, Sobol' sequence)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 8 or n & (n - 1):
        raise InputError(f"samples = {show(n)} must be a power of two, at least 8 (e.g. 64, 1024)")
    return int(n)


def sobol_samples(ranges: Ranges, n: int, seed: int = SEED) -> np.ndarray:
    """Saltelli's samples for first- and total-order indices (n (D + 2) x D, unit cube); the
    first n/2 (D + 2) rows are the samples of n/2."""
    from SALib.sample import sobol
    return sobol.sample(ranges.problem(), check_samples(n), calc_second_order=False, seed=seed)


def sobol_indices(ranges: Ranges, Y: dict, seed: int = SEED) -> "pd.DataFrame":
    """First- and total-order Sobol indices with their 95 % confidence half-widths (SALib's
    bootstrap) per output and quantity, from the outputs ``Y`` of :func:`sobol_samples`."""
    import pandas as pd
    from SALib.analyze import sobol
    rows = []
    for out, y in Y.items():
        if not np.all(np.isfinite(y)):
            raise InputError(f"output {out} has {int((~np.isfinite(y)).sum())} values that are not finite")
        r = sobol.analyze(ranges.problem(), np.asarray(y, float), calc_second_order=False, conf_level=0.95,
                          seed=seed)
        for j, name in enumerate(ranges.names):
            rows.append({"output": out, "quantity": name, "S1": r["S1"][j], "S1_conf": r["S1_conf"][j],
                         "ST": r["ST"][j], "ST_conf": r["ST_conf"][j]})
    return pd.DataFrame(rows)


def top(indices, k: int = TOP) -> dict:
    """{output: its k quantities of largest total-order index, largest first}."""
    return {out: list(g.nlargest(k, "ST")["quantity"]) for out, g in indices.groupby("output", sort=False)}


def ranking_gaps(ranges: Ranges, Y: dict, seed: int = SEED, k: int = TOP + 1) -> "pd.DataFrame":
    """Per output, every pair of its ``k`` quantities of largest total-order index: the
    difference of their indices, its 95 % confidence half-width by SALib's bootstrap paired
    (the same resamples for both indices, so what they share cancels), whether the difference
    exceeds it (the study orders the pair), and the N at which the half-width at N/2 would
    equal the difference (the half-width falling as 1/sqrt(N))."""
    import pandas as pd
    from scipy.stats import norm
    from SALib.analyze import sobol
    z = norm.ppf(0.975)
    rows = []
    for out, y in Y.items():
        r = sobol.analyze(ranges.problem(), np.asarray(y, float), calc_second_order=False, conf_level=0.95,
                          seed=seed, keep_resamples=True)
        st, resampled = r["ST"], r["ST_conf_all"]                           # D, resamples x D
        n = len(y) // (len(ranges.names) + 2)
        order = np.argsort(-st, kind="stable")[:k]
        for i, a in enumerate(order):
            for j, b in zip(range(i + 1, k), order[i + 1:]):
                diff = st[a] - st[b]
                width = z * np.std(resampled[:, a] - resampled[:, b], ddof=1)
                rows.append({"output": out, "rank": i + 1, "quantity": ranges.names[a], "other rank": j + 1,
                             "other": ranges.names[b], "ST difference": diff, "its 95 % half-width": width,
                             "ordered": diff > width, "adjacent": j == i + 1,
                             "N to order": 2 * n * (width / diff) ** 2 if diff > 0 else math.inf})
    return pd.DataFrame(rows)


def convergence(full, half, gaps) -> "pd.DataFrame":
    """Per output: the largest total-order confidence half-width at N, whether it is at most
    :data:`MAX_HALF_WIDTH`, the top-:data:`TOP` ranking at N and at N/2, whether they agree,
    and, where they do not, whether every pair of quantities they order differently is a pair
    the study cannot order (``gaps``, :func:`ranking_gaps`: its paired difference within its
    half-width; a quantity that leaves the top is never such a pair)."""
    import pandas as pd
    t_full, t_half = top(full), top(half)
    unordered = {(r["output"], r["quantity"], r["other"]) for _, r in gaps[~gaps["ordered"]].iterrows()}
    rows = []
    for out, g in full.groupby("output", sort=False):
        width = float(g["ST_conf"].max())
        a, b = t_full[out], t_half[out]
        pos = {q: i for i, q in enumerate(b)}
        swapped = [(p, q) for i, p in enumerate(a) for q in a[i + 1:] if q not in pos or (p in pos and pos[q] < pos[p])]
        swapped += [(q, None) for q in b if q not in a]
        ties = all((out, p, q) in unordered for p, q in swapped)
        rows.append({"output": out, "largest ST half-width": width, "half-width ok": width <= MAX_HALF_WIDTH,
                     f"top {TOP} at N": ", ".join(a), f"top {TOP} at N/2": ", ".join(b), "ranking ok": a == b,
                     "reordered indices tied": a != b and ties})
    return pd.DataFrame(rows)


ZETA1 = "lowest mode's damping ratio [-]"


def bands(Y: dict, d: int) -> "pd.DataFrame":
    """Per output, and for the lowest mode's damping ratio ``zeta1`` (from its frequency and
    decay rate), from the N base samples (every (d + 2)-th row of the Saltelli samples, a
    Sobol' sequence over the ranges): mean, standard deviation and the 5, 50 and 95 %
    quantiles."""
    import pandas as pd
    rows = []
    labels = OUTPUTS | {"zeta1": ZETA1}
    for out, y in (Y | {"zeta1": Y["decay1"] / (2 * np.pi * Y["f1"])}).items():
        base = np.asarray(y)[::d + 2]
        q5, q50, q95 = np.percentile(base, [5, 50, 95])
        rows.append({"output": out, "label": labels[out], "mean": base.mean(), "std": base.std(ddof=1),
                     "p5": q5, "p50": q50, "p95": q95, "samples": base.size})
    return pd.DataFrame(rows)


def base_samples(study: "SobolStudy", ranges: Ranges) -> dict:
    """The N base samples of a study (every (D + 2)-th row, a Sobol' sequence over the
    ranges): {quantity: values in its units} and {output: values}, for conditional bands."""
    d = len(ranges.quantities)
    return {"quantities": ranges.values(study.samples[::d + 2]),
            "outputs": {k: np.asarray(v)[::d + 2] for k, v in study.outputs.items()}}


def morris(ranges: Ranges, trajectories: int = 50, levels: int = 4, seed: int = SEED, vehicle=None,
           progress=None, track=None, executor=None, store=None) -> "pd.DataFrame":
    """Morris screening (SALib): per output and quantity mu* (the mean absolute elementary
    effect over the unit range), its 95 % confidence half-width, mu and sigma, from
    ``trajectories`` trajectories of ``levels`` levels."""
    import pandas as pd
    from SALib.analyze import morris as analyze
    from SALib.sample import morris as sample
    if isinstance(trajectories, bool) or not isinstance(trajectories, (int, np.integer)) or trajectories < 2:
        raise InputError(f"trajectories = {show(trajectories)} must be a whole number >= 2")
    X = sample.sample(ranges.problem(), int(trajectories), num_levels=levels, seed=seed)
    Y = evaluate(X, ranges, vehicle, track, progress=progress, executor=executor, store=store)
    rows = []
    for out, y in Y.items():
        r = analyze.analyze(ranges.problem(), X, np.asarray(y, float), conf_level=0.95, num_levels=levels, seed=seed)
        for j, name in enumerate(ranges.names):
            rows.append({"output": out, "quantity": name, "mu_star": r["mu_star"][j],
                         "mu_star_conf": r["mu_star_conf"][j], "mu": r["mu"][j], "sigma": r["sigma"][j]})
    return pd.DataFrame(rows)


@dataclass
class SobolStudy:
    """A Sobol study: ``n`` base samples, its unit-cube ``samples`` and the outputs Y there, the indices at N and at
    N/2 (the first half of the same samples), the gaps between its top indices
    (:func:`ranking_gaps`), the convergence table, the output bands and the
    fraction of statically unstable samples (load factor < 1, kept)."""

    n: int
    evaluations: int
    samples: np.ndarray
    outputs: dict
    indices: object
    half: object
    gaps: object
    convergence: object
    bands: object
    unstable: float


def sobol_study(ranges: Ranges, n: int, seed: int = SEED, vehicle=None, progress=None, track=None, executor=None,
                store=None) -> SobolStudy:
    """Sample, evaluate and analyse (:func:`sobol_samples`, :func:`evaluate` on ``track``,
    default :data:`TRACK_FILE`; :func:`sobol_indices` at N and N/2, :func:`convergence`,
    :func:`ranking_gaps`, :func:`bands`)."""
    X = sobol_samples(ranges, n, seed)
    Y = evaluate(X, ranges, vehicle, track, progress=progress, executor=executor, store=store)
    d = len(ranges.quantities)
    full = sobol_indices(ranges, Y, seed)
    half = sobol_indices(ranges, {k: v[:n // 2 * (d + 2)] for k, v in Y.items()}, seed)
    gaps = ranking_gaps(ranges, Y, seed)
    return SobolStudy(n=n, evaluations=len(X), samples=X, outputs=Y, indices=full, half=half, gaps=gaps,
                      convergence=convergence(full, half, gaps), bands=bands(Y, d),
                      unstable=float(np.mean(Y["load_factor"] < 1.0)))


CURVE_RADIUS = 100.0        # m: the second study's curve
CURVE_CANT_DEG = 0.0        # the loaded car (AW2) cannot stand on 2 degrees or more (chapter "Curves")


def curve_chunk(u, ranges: Ranges, vehicle: Vehicle, radius: float, cant_deg: float) -> dict:
    """The allowed speed (km/h; 0 where no speed meets the limits, the car cannot stand on the
    cant, or no quasi-static balance is found: ``failed``) of each sample of ``u`` on one
    curve, by :func:`~monorail_model.studies.curve_limits.allowed_speed` (module-level: a
    worker runs it)."""
    from monorail_model.studies.curve_limits import allowed_speed
    from monorail_model.vehicle.model import build_model
    values = vehicle_values(vehicle, ranges.values(u))
    speeds, failed = [], []
    for j in range(len(u)):
        variant = vehicle.with_changes({k: float(v[j]) for k, v in values.items()})
        try:
            speed = allowed_speed(build_model(variant, ranges.load_case), radius, cant_deg)["allowed_speed_kmh"]
        except np.linalg.LinAlgError:        # no quasi-static balance found (a contact open, a motion free)
            speed = math.nan
            failed.append(True)
        else:
            failed.append(False)
        speeds.append(0.0 if math.isnan(speed) else speed)
    return {"allowed_speed": np.array(speeds), "failed": np.array(failed)}


def curve_morris(ranges: Ranges, trajectories: int = 10, levels: int = 4, seed: int = SEED, vehicle=None,
                 radius: float = CURVE_RADIUS, cant_deg: float = CURVE_CANT_DEG, progress=None, executor=None,
                 store=None) -> tuple:
    """The second study: Morris screening of the allowed speed (km/h) on one curve over the
    vehicle quantities of ``ranges`` (the track's roughness does not enter a quasi-static
    balance), one sample a chunk: the table (columns as :func:`morris`'s, output
    ``allowed_speed``), the allowed speed of every sample and where no balance was found."""
    import pandas as pd
    from SALib.analyze import morris as analyze
    from SALib.sample import morris as sample

    from monorail_model.studies.executor import ChunkStore, run_chunks
    vehicle = load_vehicle(vehicle or "data/vehicles/reference.yaml")
    sub = Ranges(tuple(q for q in ranges.quantities if q.group == "vehicle"), ranges.load_case, ranges.source)
    X = sample.sample(sub.problem(), int(trajectories), num_levels=levels, seed=seed)
    chunks = [(X[i:i + 1], sub, vehicle, float(radius), float(cant_deg)) for i in range(len(X))]
    if store is not None:
        store = ChunkStore(store, {"what": "sensitivity.curve_morris", "samples": hashlib.sha256(X.tobytes()).hexdigest(),
                                   "inputs": hashlib.sha256(repr((sub.quantities, sub.load_case, vehicle.data, radius,
                                                                  cant_deg)).encode()).hexdigest()}, len(chunks))
    parts = run_chunks(curve_chunk, chunks, executor, store, progress)
    y = np.concatenate([p["allowed_speed"] for p in parts])
    failed = np.concatenate([p["failed"] for p in parts])
    r = analyze.analyze(sub.problem(), X, y, conf_level=0.95, num_levels=levels, seed=seed)
    table = pd.DataFrame({"output": "allowed_speed", "quantity": sub.names, "mu_star": r["mu_star"],
                          "mu_star_conf": r["mu_star_conf"], "mu": r["mu"], "sigma": r["sigma"]})
    return table, y, failed
