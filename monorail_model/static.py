"""Static deflection under gravity and steady loads, and the static tyre and wheel forces."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.linalg

from .model import DOF_NAMES, Model, dof_index


@dataclass
class StaticResult:
    """``displacement``: 15-vector (m, rad) in DOF order from the unloaded springs;
    ``forces``: every tyre and wheel, ``force`` in N, compression positive;
    ``suspension``: the air-spring forces (N; vertical compression positive, lateral and
    longitudinal as the force on the car body along +axis); ``load``: the applied
    generalized force."""

    displacement: np.ndarray
    forces: pd.DataFrame
    suspension: pd.DataFrame
    load: np.ndarray

    @property
    def deflection(self) -> pd.Series:
        return pd.Series(self.displacement, index=DOF_NAMES, name="static deflection")


def element_forces(model: Model, q: np.ndarray, r=None) -> np.ndarray:
    """Force (N) in every element for displacements ``q`` (and contact inputs ``r``), signed
    so that positive is compression of a tyre or wheel, or of an air spring vertically.

    ``q`` may be (15,) or (n, 15); ``r`` the matching track input per element (0 for air
    springs). The elastic part only: add ``damping_forces`` for a moving car.
    """
    q = np.asarray(q, float)
    delta = q @ model.rows.T
    if r is not None:
        delta = delta - r
    return -delta * model.elements["k"].to_numpy() * _compression_sign(model)


def _compression_sign(model: Model) -> np.ndarray:
    """+1 where -k*delta is compression; the right-hand (side -1) lateral wheels are mirrored."""
    e = model.elements
    lateral_wheel = e["type"].isin(["guide_wheel", "stabilizing_wheel"]).to_numpy()
    return np.where(lateral_wheel, e["side"].to_numpy(float), 1.0)


def static_response(model: Model, lateral_force: float = 0.0, roll_moment: float = 0.0) -> StaticResult:
    """Solve K x = F for gravity plus a steady lateral force (N, +y) and roll moment (N m,
    about +x) at the car-body CG; return deflections and tyre and wheel forces."""
    F = model.gravity_force()
    F[dof_index("car_y")] += lateral_force
    F[dof_index("car_roll")] += roll_moment
    x = scipy.linalg.solve(model.K, F, assume_a="pos")
    force = element_forces(model, x)
    e = model.elements
    table = e[["name", "type", "body_a", "body_b", "x", "y", "z", "axis"]].copy()
    table["deflection"] = x @ model.rows.T
    table["force"] = force
    contact = (e["body_b"] == "track").to_numpy()
    return StaticResult(displacement=x,
                        forces=table[contact].reset_index(drop=True),
                        suspension=table[~contact].reset_index(drop=True),
                        load=F)


def resultants(model: Model, result: StaticResult, lateral_force: float = 0.0,
               roll_moment: float = 0.0) -> dict:
    """Net force (y, z; N) and moments (roll, pitch, yaw about the origin; N m) on the whole
    car from the contact forces as physical vectors at their contact points, gravity at each
    CG and the applied lateral force and roll moment: all zero at equilibrium. An independent
    check of K x = F: it uses only the forces and the geometry, not the stiffness matrix."""
    f = result.forces
    fz = np.where(f.axis == "z", f.force, 0.0)                        # a tyre pushes up
    fy = np.where(f.axis == "y", np.sign(f.y) * f.force, 0.0)         # a wheel pushes outward
    b = model.bodies
    weight = b["mass"] * model.gravity
    return {"F_y": fy.sum() + lateral_force,
            "F_z": fz.sum() - weight.sum(),
            "M_roll": (f.y * fz - f.z * fy).sum() - b.at["car", "z"] * lateral_force + roll_moment,
            "M_pitch": (-f.x * fz).sum() + (b["x"] * weight).sum(),
            "M_yaw": (f.x * fy).sum()}
