"""The 15-DOF car: bodies, suspension elements and the direct assembly of M, C, K.

This is the numeric route: every element is a linear spring-damper along one frame axis,
whose deformation is ``a @ q`` (minus the track input for a contact), with ``a`` the
element's row of small-angle kinematic coefficients (spec Sections 1-2). Then
``K = sum k a a^T`` and ``C = sum c a a^T``. The Lagrange route in :mod:`.lagrange` derives
the same matrices independently.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import scipy.linalg

from .vehicle import InputError, Vehicle, load_vehicle

BODIES = ("car", "front", "rear")
MOTIONS = ("y", "z", "roll", "pitch", "yaw")
DOF_NAMES = tuple(f"{b}_{m}" for b in BODIES for m in MOTIONS)
DOF_UNITS = tuple("rad" if m in ("roll", "pitch", "yaw") else "m" for b in BODIES for m in MOTIONS)
CONTACT_TYPES = ("running_tyre", "guide_wheel", "stabilizing_wheel")


def dof_index(name: str) -> int:
    """Index of a DOF by name (``"car_z"``), with an error listing the names."""
    try:
        return DOF_NAMES.index(name)
    except ValueError:
        raise InputError(f"unknown DOF {name!r} (one of {', '.join(DOF_NAMES)})") from None


def loaded_car_body(vehicle: Vehicle, passengers: int) -> dict:
    """Mass properties of the car body with its payload (spec Section 3), about the new CG."""
    body, pay = vehicle["car_body"], vehicle["payload"]
    mb, zb = body["mass"], body["cg_height"]
    mp, zp = passengers * pay["passenger_mass"], pay["height"]
    L, W = pay["length"], pay["width"]
    m = mb + mp
    z = (mb * zb + mp * zp) / m
    return {
        "passengers": passengers,
        "payload_mass": mp,
        "mass": m,
        "cg_height": z,
        "roll_inertia": body["roll_inertia"] + mb * (zb - z) ** 2 + mp * (W**2 / 12 + (zp - z) ** 2),
        "pitch_inertia": body["pitch_inertia"] + mb * (zb - z) ** 2 + mp * (L**2 / 12 + (zp - z) ** 2),
        "yaw_inertia": body["yaw_inertia"] + mp * (L**2 + W**2) / 12,
    }


def body_table(vehicle: Vehicle, passengers: int) -> pd.DataFrame:
    """The three bodies' mass properties and CG positions (m, kg, kg m^2)."""
    car = loaded_car_body(vehicle, passengers)
    bog = vehicle["bogie"]
    a = bog["half_spacing"]
    rows = [dict(body="car", x=0.0, z=car["cg_height"],
                 **{k: car[k] for k in ("mass", "roll_inertia", "pitch_inertia", "yaw_inertia")})]
    for name, xb in (("front", a), ("rear", -a)):
        rows.append(dict(body=name, x=xb, z=bog["cg_height"],
                         **{k: bog[k] for k in ("mass", "roll_inertia", "pitch_inertia", "yaw_inertia")}))
    return pd.DataFrame(rows).set_index("body")


def element_table(vehicle: Vehicle) -> pd.DataFrame:
    """Every spring-damper element: name, type, bodies, attachment point, axis, k, c.

    ``body_b`` is ``"track"`` for the contacts; ``input`` says which irregularity drives a
    contact; ``side`` is +1 left, -1 right. Contact positions in y are drawn at the beam
    face for the guide and stabilizing wheels (they drop out of a y-axis row).
    """
    g, s, o = vehicle["geometry"], vehicle["suspension"], vehicle["outline"]
    b, d_r, b_g = g["axle_half_wheelbase"], g["running_tyre_half_track"], g["guide_wheel_half_base"]
    y_wheel = o["beam_width"] / 2 + o["guide_wheel_diameter"] / 2
    rows = []

    def add(name, typ, body_a, body_b, x, y, z, axis, k, c, inp, side):
        rows.append(dict(name=name, type=typ, body_a=body_a, body_b=body_b, x=x, y=y, z=z,
                         axis=axis, k=k, c=c, input=inp, side=side))

    for bogie, xb in (("front", vehicle["bogie"]["half_spacing"]),
                      ("rear", -vehicle["bogie"]["half_spacing"])):
        for side, sname in ((1, "L"), (-1, "R")):
            for ax, aname in ((1, "fore"), (-1, "aft")):
                rt = s["running_tyre"]
                add(f"{bogie}.running_tyre.{aname}.{sname}", "running_tyre", bogie, "track",
                    xb + ax * b, side * d_r, 0.0, "z",
                    rt["vertical_stiffness"], rt["vertical_damping"], "vertical", side)
            for ax, aname in ((1, "fore"), (-1, "aft")):
                gw = s["guide_wheel"]
                add(f"{bogie}.guide_wheel.{aname}.{sname}", "guide_wheel", bogie, "track",
                    xb + ax * b_g, side * y_wheel, g["guide_wheel_height"], "y",
                    gw["radial_stiffness"], gw["radial_damping"], "lateral", side)
            sw = s["stabilizing_wheel"]
            add(f"{bogie}.stabilizing_wheel.{sname}", "stabilizing_wheel", bogie, "track",
                xb, side * y_wheel, g["stabilizing_wheel_height"], "y",
                sw["radial_stiffness"], sw["radial_damping"], "lateral", side)
            asp = s["air_spring"]
            for axis, kk, cc in (("z", asp["vertical_stiffness"], asp["vertical_damping"]),
                                 ("y", asp["lateral_stiffness"], asp["lateral_damping"]),
                                 ("x", asp["longitudinal_stiffness"], 0.0)):
                add(f"{bogie}.air_spring_{axis}.{sname}", "air_spring", "car", bogie,
                    xb, side * g["air_spring_half_span"], g["air_spring_height"], axis,
                    kk, cc, None, side)
    return pd.DataFrame(rows)


def point_row(bodies: pd.DataFrame, body: str, point, axis: str) -> np.ndarray:
    """Coefficients a (15,) with u_axis(point on body) = a @ q (small angles, spec Section 2)."""
    rx = point[0] - bodies.at[body, "x"]
    ry = point[1]
    rz = point[2] - bodies.at[body, "z"]
    coeff = {"x": (0.0, 0.0, 0.0, rz, -ry),
             "y": (1.0, 0.0, -rz, 0.0, rx),
             "z": (0.0, 1.0, ry, -rx, 0.0)}[axis]
    row = np.zeros(15)
    i = 5 * BODIES.index(body)
    row[i:i + 5] = coeff
    return row


def element_rows(bodies: pd.DataFrame, elements: pd.DataFrame) -> np.ndarray:
    """Rows a_e (n_elements x 15): deformation of element e is a_e @ q (minus its track input)."""
    rows = np.zeros((len(elements), 15))
    for i, e in enumerate(elements.itertuples()):
        p = (e.x, e.y, e.z)
        rows[i] = point_row(bodies, e.body_a, p, e.axis)
        if e.body_b != "track":
            rows[i] -= point_row(bodies, e.body_b, p, e.axis)
    return rows


@dataclass
class Model:
    """Linear 15-DOF model about static equilibrium: M q'' + C q' + K q = F (SI units)."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    bodies: pd.DataFrame
    elements: pd.DataFrame
    rows: np.ndarray
    gravity: float
    load_case: str = "custom"
    vehicle: Vehicle | None = None
    car_body: dict = field(default_factory=dict)
    dof_names: tuple = DOF_NAMES

    @property
    def contacts(self) -> pd.DataFrame:
        """The track contacts (running tyres, guide and stabilizing wheels)."""
        return self.elements[self.elements.body_b == "track"]

    def gravity_force(self) -> np.ndarray:
        """Generalized gravity force (N): -m g on each body's bounce DOF."""
        F = np.zeros(15)
        for i, body in enumerate(BODIES):
            F[5 * i + 1] = -self.bodies.at[body, "mass"] * self.gravity
        return F

    def total_weight(self) -> float:
        return float(self.bodies["mass"].sum() * self.gravity)


def assemble(bodies: pd.DataFrame, elements: pd.DataFrame, gravity: float, **info) -> Model:
    """Direct assembly of M, C, K from the body and element tables; refuses a free motion."""
    rows = element_rows(bodies, elements)
    k = elements["k"].to_numpy(float)
    c = elements["c"].to_numpy(float)
    K = rows.T @ (k[:, None] * rows)
    C = rows.T @ (c[:, None] * rows)
    M = np.diag(np.concatenate([
        bodies.loc[b, ["mass", "mass", "roll_inertia", "pitch_inertia", "yaw_inertia"]].to_numpy(float)
        for b in BODIES]))
    check_restrained(M, K, source=info.get("source", ""))
    vehicle = info.get("vehicle")
    return Model(M=M, C=C, K=K, bodies=bodies, elements=elements, rows=rows, gravity=gravity,
                 load_case=info.get("load_case", "custom"), vehicle=vehicle,
                 car_body=info.get("car_body", {}))


def check_restrained(M: np.ndarray, K: np.ndarray, source: str = "", rtol: float = 1e-9) -> None:
    """Raise :class:`InputError` naming the DOFs of any motion that no spring restrains."""
    w2, phi = scipy.linalg.eigh(K, M)
    free = np.flatnonzero(w2 < rtol * w2.max()) if w2.max() > 0 else np.arange(15)
    if free.size == 0:
        return
    motions = []
    for j in free:
        energy = np.diag(M) * phi[:, j] ** 2
        energy /= energy.sum()
        names = [DOF_NAMES[i] for i in np.argsort(energy)[::-1] if energy[i] > 0.05]
        motions.append(" + ".join(names))
    where = f"{source}: " if source else ""
    raise InputError(f"{where}{len(free)} unrestrained motion(s), no spring holds: "
                     + "; ".join(motions))


def build_model(vehicle, load_case: str = "AW0", passengers: int | None = None) -> Model:
    """Model of ``vehicle`` (a :class:`Vehicle`, dict or YAML path) at a load case.

    ``passengers`` overrides ``load_case`` with a number of passengers.
    """
    vehicle = load_vehicle(vehicle)
    if passengers is None:
        cases = vehicle["load_cases"]
        if load_case not in cases:
            raise InputError(f"{vehicle.source}: unknown load case {load_case!r} "
                             f"(load_cases has {', '.join(cases)})")
        passengers = cases[load_case]
    else:
        if isinstance(passengers, bool) or int(passengers) != passengers or passengers < 0:
            raise InputError(f"passengers = {passengers!r} must be a whole number >= 0")
        passengers, load_case = int(passengers), f"{int(passengers)} passengers"
    bodies = body_table(vehicle, passengers)
    return assemble(bodies, element_table(vehicle), vehicle["gravity"], load_case=load_case,
                    vehicle=vehicle, car_body=loaded_car_body(vehicle, passengers),
                    source=vehicle.source)
