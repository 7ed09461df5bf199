"""The inputs of a car running along a route: the track-following frame's motion and the beam
under every contact, with a track's irregularities superposed.

The car's centre runs at the constant speed V from ``s_start``: s(t) = s_start + V t. The
frame inputs (book/specification.md, "Curves") at each time are w = (Omega, Omega', beta,
beta', beta''): Omega = V kappa(s), Omega' = V^2 kappa'(s), the bank beta(s), beta' = V
beta_s(s), and beta'' the time derivative of the sampled beta' (central differences: where
the bank rate jumps, at a transition's ends, it is the impulse of that jump spread over two
steps). Each contact's input is the exact beam offset under it
along its beam section's normal (:func:`~monorail_model.track.route.beam_geometry`), computed
every ``spacing`` metres along the route, and where a contact meets a segment's end, and
interpolated by monotone piecewise cubics (PCHIP: no overshoot at the kinks; its rate V dr/ds
from their derivative), plus, when given, the irregularity a
:class:`~monorail_model.track.inputs.TrackInput` of the same model and speed puts at that
contact; with it each contact's section normal and slip direction (splined the same way and
normalised). Every contact is its own input group.
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import PchipInterpolator

from monorail_model.track.inputs import TrackInput
from monorail_model.track.route import Route, beam_geometry
from monorail_model.vehicle.schema import InputError, check_number

SPACING = 0.25           # m: the beam offsets' sampling along the route


class RouteInput:
    """Inputs of ``model`` running along ``route`` at ``speed`` (m/s) from the car centre's
    position ``s_start`` (m), with the irregularities of ``irregularity`` (a TrackInput of
    the same model and speed; None: a smooth beam)."""

    curved = True

    def __init__(self, model, route: Route, speed: float, s_start: float,
                 irregularity: TrackInput | None = None, spacing: float = SPACING):
        self.model, self.route = model, route
        self.speed = check_number(speed, "speed", "positive")
        self.s_start = check_number(s_start, "s_start", "nonneg")
        contacts = model.elements.body_b.eq("track").to_numpy()
        self.index = np.flatnonzero(contacts)
        self.group_of = np.arange(self.index.size)
        self.group_x = model.elements["x"].to_numpy(float)[self.index]
        if irregularity is not None and (irregularity.model is not model or irregularity.speed != self.speed):
            raise InputError("the irregularity must be a TrackInput of the same model and speed")
        self.irregularity = irregularity
        e = model.elements.iloc[self.index]
        self._points, self._axes = e[["x", "y", "z"]].to_numpy(float), e["axis"].to_numpy()
        reach = float(np.abs(self.group_x).max()) + 2.0
        if self.s_start < reach:
            raise InputError(f"{route.source}: s_start = {self.s_start:g} m puts the car's leading contacts "
                             f"off the route's start (at least {reach:g} m)")
        self.s_end_max = route.length - reach
        grid = np.arange(self.s_start - 1.0, self.s_end_max + spacing, spacing)
        # where a contact meets a segment's end its inputs have a kink: sample there too
        ends = np.array([g.end for g in route.segments[:-1]])
        kinks = (ends[:, None] - np.unique(self.group_x)[None, :]).ravel()
        grid = np.union1d(grid, kinks[(kinks > grid[0]) & (kinks < grid[-1])])
        grid = grid[grid <= route.length - reach + 1.0]
        grid = grid[np.concatenate([[True], np.diff(grid) > 1e-6])]
        along = np.where(self._axes == "y", 1, 2)
        distance, normal, slip = beam_geometry(route, grid, self._points, self._axes)      # every grid point at once
        rows = np.concatenate([distance * normal[:, np.arange(along.size), along],
                               normal.reshape(grid.size, -1), slip.reshape(grid.size, -1)], axis=1)
        self._spline = PchipInterpolator(grid, rows, axis=0)
        self._rate = self._spline.derivative()
        self._n = along.size

    @property
    def t_entry(self) -> float:
        return self.irregularity.t_entry if self.irregularity is not None else 0.0

    def duration_to(self, s_end: float) -> float:
        """The time (s) the car centre takes from s_start to ``s_end`` (m)."""
        if not self.s_start < s_end <= self.s_end_max:
            raise InputError(f"{self.route.source}: s_end = {s_end:g} m must lie after s_start = "
                             f"{self.s_start:g} m and keep the car on the route (at most {self.s_end_max:g} m)")
        return (s_end - self.s_start) / self.speed

    def position(self, t):
        """The car centre's route position s (m) at times t (s)."""
        return self.s_start + self.speed * np.asarray(t, float)

    def _within(self, s):
        if np.any(s > self.s_end_max + 1e-9):
            raise InputError(f"{self.route.source}: the car would run off the route's end "
                             f"(its centre beyond {self.s_end_max:g} m)")
        return s

    def group_inputs(self, t):
        """Each contact's input r and r' (n_t x contacts, m and m/s): beam offset plus irregularity."""
        s = self._within(self.position(t))
        n = self._n
        r, rd = self._spline(s)[..., :n], self.speed * self._rate(s)[..., :n]
        if self.irregularity is not None:
            ri, rdi = self.irregularity.inputs(t)
            r, rd = r + ri, rd + rdi
        return r, rd

    def frame_inputs(self, t) -> np.ndarray:
        """w = (Omega, Omega', beta, beta', beta'') (n_t x 5) at times t (s), evenly spaced."""
        t = np.asarray(t, float)
        s = self._within(self.position(t))
        V, route = self.speed, self.route
        w = np.column_stack([V * route.curvature(s), V**2 * route.curvature_rate(s), route.bank(s),
                             V * route.bank_rate(s), np.zeros_like(s)])
        if t.size > 1:
            w[:, 4] = np.gradient(w[:, 3], t)
        return w

    def directions(self, t):
        """Each contact's beam normal and slip direction (n_t x contacts x 3 each, frame
        components, unit) at times t (s)."""
        values = self._spline(self._within(self.position(t)))
        n = self._n
        out = []
        for block in (values[..., n:4 * n], values[..., 4 * n:]):
            v = block.reshape(block.shape[:-1] + (n, 3))
            out.append(v / np.linalg.norm(v, axis=-1, keepdims=True))
        return tuple(out)
