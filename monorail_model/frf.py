"""Frequency response from track irregularity to the car's responses, and stationary random
response through it.

At speed V a profile component of wavelength lambda excites at f = V / lambda. Taking the
profile under the car centre, r0(t) = exp(i w t), as the input, the contact at x_k sees
exp(i w (t + x_k / V)) (the wheelbase filter), and the complex response per unit profile
amplitude is X(w) = (K - w^2 M + i w C)^-1 sum_k a_k (k_k + i w c_k) exp(i w x_k / V).
For a random profile of one-sided displacement PSD G_d(n) (m^3, n in cycles/m) the input
PSD in time is G_d(f / V) / V (m^2/Hz), and an output y has the PSD |H_y|^2 G_d(f/V)/V.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import Model, point_row
from .track import TrackInput, ZeroProfile
from .vehicle import InputError

DIRECTIONS = ("vertical", "lateral")


def floor_points(model: Model) -> list:
    """Evaluation points on the car-body floor: (name, x, y, z) at x = +a, 0, -a (over the
    bogie centres and the car centre) and y = 0 and 1.0 m, z = the floor height."""
    a = model.bodies.at["front", "x"]
    z = model.vehicle["outline"]["floor_height"] if model.vehicle is not None else 1.2
    out = []
    for xname, x in (("front", a), ("centre", 0.0), ("rear", -a)):
        for y in (0.0, 1.0):
            out.append((f"{xname}, y={y:g} m", x, y, z))
    return out


def _track(model: Model, speed: float) -> TrackInput:
    return TrackInput(model, ZeroProfile(), ZeroProfile(), speed, 0.0)


@dataclass
class ResponseFRF:
    """X (n_f x 15): complex response per unit profile amplitude under the car centre, for
    one direction of irregularity; ``frequencies_hz``; ``speed`` (m/s)."""

    model: Model
    direction: str
    speed: float
    frequencies_hz: np.ndarray
    X: np.ndarray
    track: TrackInput

    @property
    def omega(self) -> np.ndarray:
        return 2 * np.pi * self.frequencies_hz

    def point_acceleration(self, x, y, z, axis) -> np.ndarray:
        """Car-body acceleration at a body point along ``axis`` ('y' or 'z'), per unit input."""
        c = point_row(self.model.bodies, "car", (x, y, z), axis)
        return -self.omega**2 * (self.X @ c)

    def element_deflection(self, name: str) -> np.ndarray:
        """Deformation of an element (m per m of profile); for a contact, minus its input."""
        e = self.model.elements
        hits = np.flatnonzero(e.name.to_numpy() == name)
        if hits.size == 0:
            raise InputError(f"unknown element {name!r}")
        i = int(hits[0])
        delta = self.X @ self.model.rows[i]
        if e.body_b.iat[i] == "track":
            follows = (e.input.iat[i] == self.direction)
            delta = delta - follows * np.exp(1j * self.omega * e.x.iat[i] / self.speed)
        return delta

    def element_force(self, name: str) -> np.ndarray:
        """Dynamic force in an element (N per m of profile), -(k + i w c) delta."""
        e = self.model.elements.set_index("name").loc[name]
        return -(e["k"] + 1j * self.omega * e["c"]) * self.element_deflection(name)


def response_frf(model: Model, speed: float, frequencies_hz, direction: str) -> ResponseFRF:
    """The complex response per unit profile amplitude at the given frequencies (Hz)."""
    if direction not in DIRECTIONS:
        raise InputError(f"unknown direction {direction!r} (vertical or lateral)")
    if speed <= 0:
        raise InputError(f"speed = {speed!r} must be positive")
    f = np.atleast_1d(np.asarray(frequencies_hz, float))
    w = 2 * np.pi * f
    track = _track(model, speed)
    mask = track.group_vertical if direction == "vertical" else ~track.group_vertical
    phase = np.exp(1j * np.outer(w, track.group_x[mask]) / speed)            # n_f x groups
    F = phase @ track.Bk[:, mask].T + 1j * w[:, None] * (phase @ track.Bc[:, mask].T)
    D = model.K[None] - w[:, None, None] ** 2 * model.M[None] + 1j * w[:, None, None] * model.C[None]
    X = np.linalg.solve(D, F[..., None])[..., 0]
    return ResponseFRF(model, direction, speed, f, X, track)


def response_psd(frf_values: np.ndarray, frequencies_hz, speed: float, profile_psd) -> np.ndarray:
    """One-sided PSD of an output in time (units^2/Hz) from its FRF and a spatial profile
    PSD ``profile_psd(n)`` (m^3): |H|^2 G_d(f/V) / V."""
    f = np.asarray(frequencies_hz, float)
    return np.abs(frf_values) ** 2 * profile_psd(f / speed) / speed


def rms_from_psd(psd, frequencies_hz) -> float:
    """Square root of the integral of a PSD over its frequency grid (trapezoidal)."""
    return float(np.sqrt(np.trapezoid(psd, frequencies_hz)))
