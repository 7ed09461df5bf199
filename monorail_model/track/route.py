"""A route: the beam's centreline as straights, clothoid transitions and circular arcs, with its
cant and its spans (``data/routes/*.yaml``, read by the package's one YAML loader).

Along the route coordinate s (m), every segment has a length and:

* ``straight``: curvature 0, cant 0;
* ``arc``: signed radius R (m, positive turning left) and cant (degrees in the file, positive
  raising the outer side, negative the inner one), both constant: curvature kappa = 1/R; the
  bank, the beam's roll about the route direction (right-handed, positive raising the left
  side), is then -sign(kappa) x cant (the outer side of a left curve is the right one);
* ``transition``: a clothoid between its neighbours: the curvature, the cant and the bank run
  linearly in s from the previous segment's end values to the next one's start values (so a
  transition needs a straight or an arc on each side, and the bank stays continuous even
  between arcs of opposite hands).

The heading is psi(s) = psi_0 + integral of kappa ds, in closed form per segment (linear on an
arc, quadratic on a transition), and the centreline's position (x, y) its integral,
(cos psi, sin psi), by Gauss-Legendre quadrature on each segment (exact for straights and
arcs to round-off, and for clothoids to the quadrature's order). Spans: ``span_length`` (m)
with the joints at its multiples from ``joints_from`` (m), or an explicit list ``joints``.
Cant in degrees in files and on the command line, radians in code.

``beam_offsets`` gives, exactly (Newton), the distances from a car's contacts, placed in a
frame that follows the track at s, to the beam's surfaces swept along the route;
``beam_offsets_linear`` their first-order closed form in curvature and bank change.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from functools import cached_property
from pathlib import Path

import numpy as np

from monorail_model.track.scenarios import _check_keys as _keys
from monorail_model.vehicle.loader import InputError, read_yaml, show
from monorail_model.vehicle.schema import check_number

KINDS = {"straight": ("type", "length"), "arc": ("type", "length", "radius", "cant_deg"),
         "transition": ("type", "length")}
TOP_KEYS = ("name", "segments", "spans")
MAX_CANT_DEG = 15.0          # a straddle beam's cant; metro lines stop near 6-8 degrees
MIN_RADIUS = 20.0            # m: below any monorail's turning radius (about 40-50 m)
MAX_LENGTH = 1e5             # m: one segment
GAUSS = np.polynomial.legendre.leggauss(24)
NEWTON_TOL = 1e-12           # m: the beam offsets' last Newton step
NEWTON_STEPS = 30


@dataclass(frozen=True)
class Segment:
    """One piece of the route from ``start`` (m) of ``length`` (m): curvature, cant and signed
    bank (1/m, rad, rad) at its start and end (equal on straights and arcs), heading at its
    start (rad)."""

    kind: str
    start: float
    length: float
    kappa0: float
    kappa1: float
    cant0: float
    cant1: float
    bank0: float
    bank1: float
    heading0: float

    @property
    def end(self) -> float:
        return self.start + self.length

    def heading(self, u):
        """Heading (rad) at distance ``u`` (m) into the segment."""
        return self.heading0 + self.kappa0 * u + (self.kappa1 - self.kappa0) * u**2 / (2 * self.length)


@dataclass(frozen=True)
class Route:
    """A checked route: its segments, joints (m) and the start of each segment's centreline."""

    name: str
    segments: tuple
    joints: np.ndarray
    origins: np.ndarray          # (segments, 2): x, y (m) at each segment's start
    source: str = "<dict>"

    @property
    def length(self) -> float:
        return self.segments[-1].end

    @cached_property
    def table(self) -> dict:
        """Each segment field as an array over the segments ({field: (segments,)})."""
        return {f.name: np.array([getattr(g, f.name) for g in self.segments]) for f in fields(Segment)
                if f.name != "kind"}

    def _where(self, s):
        s = np.asarray(s, float)
        if np.any((s < 0) | (s > self.length)):
            raise InputError(f"{self.source}: s must lie in [0, {self.length:g}] m along the route")
        starts = self.table["start"]
        i = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, len(self.segments) - 1)
        return s, i, s - starts[i]

    def _ends(self, s, a: str, b: str):
        """Segment start and end values of fields ``a``, ``b``, its length (m) and ``u`` (m) at ``s``."""
        s, i, u = self._where(s)
        t = self.table
        return t[a][i], t[b][i], t["length"][i], u

    def _field(self, s, a: str, b: str):
        lo, hi, L, u = self._ends(s, a, b)
        return lo + (hi - lo) * u / L

    def _rate(self, s, a: str, b: str):
        lo, hi, L, _ = self._ends(s, a, b)
        return (hi - lo) / L

    def curvature(self, s):
        """kappa (1/m, positive turning left) at route position ``s`` (m)."""
        return self._field(s, "kappa0", "kappa1")

    def cant(self, s):
        """Cant (rad, positive raising the outer side) at ``s`` (m)."""
        return self._field(s, "cant0", "cant1")

    def bank(self, s):
        """Bank (rad): the beam's roll about the direction of travel at ``s`` (m), positive raising
        the left side; -sign(kappa) x cant on an arc, linear over a transition."""
        return self._field(s, "bank0", "bank1")

    def curvature_rate(self, s):
        """d kappa / ds (1/m^2) at ``s`` (m): constant per segment, 0 on straights and arcs."""
        return self._rate(s, "kappa0", "kappa1")

    def bank_rate(self, s):
        """d bank / ds (rad/m) at ``s`` (m): constant per segment, 0 on straights and arcs."""
        return self._rate(s, "bank0", "bank1")

    def _heading(self, i, u):
        """Heading (rad) at distances ``u`` (m) into segments ``i`` (any shape, broadcast)."""
        h0, k0, k1, L = (self.table[a][i] for a in ("heading0", "kappa0", "kappa1", "length"))
        return h0 + k0 * u + (k1 - k0) * u**2 / (2 * L)

    def heading(self, s):
        """Heading psi (rad) of the centreline at ``s`` (m), 0 at the route's start."""
        s, i, u = self._where(s)
        return self._heading(i, u)

    def position(self, s):
        """Centreline (x, y) (m) at ``s`` (m): the integral of (cos psi, sin psi) from the
        segment's start, by :data:`GAUSS` (exact to round-off: psi is quadratic in u)."""
        s, i, u = self._where(s)
        x, w = GAUSS
        u = np.asarray(u)[..., None]
        psi = self._heading(np.asarray(i)[..., None], 0.5 * u * (x + 1))
        return self.origins[i] + 0.5 * u * np.stack([np.sum(w * np.cos(psi), -1), np.sum(w * np.sin(psi), -1)], -1)

    def spans(self, s):
        """Index of the span and the distance into it (m) at ``s``."""
        s = np.asarray(s, float)
        k = np.clip(np.searchsorted(self.joints, s, side="right") - 1, 0, max(len(self.joints) - 1, 0))
        return k, s - self.joints[k]


def _integrate(seg: Segment, u: float) -> np.ndarray:
    """The displacement (x, y) from a segment's start to distance ``u`` along it."""
    if u <= 0:
        return np.zeros(2)
    x, w = GAUSS
    t = 0.5 * u * (x + 1)
    psi = seg.heading(t)
    return 0.5 * u * np.array([np.sum(w * np.cos(psi)), np.sum(w * np.sin(psi))])


def _number(data, key, where, kind, lo, hi, unit):
    path = f"{where}.{key}"
    value = check_number(data[key], path, kind)
    if not lo <= abs(value) <= hi:
        raise InputError(f"{path} = {show(value)} is outside {lo:g} to {hi:g} {unit} (in magnitude)")
    return value


def parse_route(data, source: str = "<dict>") -> Route:
    """Check a route mapping (the file's layout); every error names ``source``, key and value."""
    try:
        _keys(data, TOP_KEYS, "")
        name = data["name"]
        if not isinstance(name, str) or not name.strip():
            raise InputError(f"name = {show(name)} must be a non-empty text")
        raw = data["segments"]
        if not isinstance(raw, list) or not raw:
            raise InputError(f"segments = {show(raw)} must be a non-empty list of segments")
        parsed = []
        for n, seg in enumerate(raw):
            where = f"segments[{n}]"
            kind = seg.get("type") if isinstance(seg, dict) else None
            if kind not in KINDS:
                raise InputError(f"{where}.type = {show(kind)} must be one of {', '.join(KINDS)}")
            _keys(seg, KINDS[kind], where)
            length = _number(seg, "length", where, "positive", 0.0, MAX_LENGTH, "m")
            kappa = cant = 0.0
            if kind == "arc":
                radius = _number(seg, "radius", where, "real", MIN_RADIUS, math.inf, "m")
                kappa = 1.0 / radius
                cant = math.radians(_number(seg, "cant_deg", where, "real", 0.0, MAX_CANT_DEG, "degrees"))
            parsed.append((kind, length, kappa, cant, -float(np.sign(kappa)) * cant, where))
        segments, s, heading = [], 0.0, 0.0
        for n, (kind, length, kappa, cant, bank, where) in enumerate(parsed):
            if kind == "transition":
                if n == 0 or n == len(parsed) - 1 or "transition" in (parsed[n - 1][0], parsed[n + 1][0]):
                    raise InputError(f"{where}: a transition needs a straight or an arc on each side")
                (k0, c0, b0), (k1, c1, b1) = parsed[n - 1][2:5], parsed[n + 1][2:5]
            else:
                k0, c0, b0 = k1, c1, b1 = kappa, cant, bank
            if kind != "transition" and n > 0 and parsed[n - 1][0] != "transition" and \
                    (parsed[n - 1][2], parsed[n - 1][3]) != (kappa, cant):
                raise InputError(f"{where}: its curvature or cant jumps from the previous segment's; "
                                 "put a transition between them")
            seg = Segment(kind, s, length, k0, k1, c0, c1, b0, b1, heading)
            segments.append(seg)
            s, heading = seg.end, seg.heading(length)
        origins = np.zeros((len(segments), 2))
        for n in range(1, len(segments)):
            origins[n] = origins[n - 1] + _integrate(segments[n - 1], segments[n - 1].length)
        spans = _keys(data["spans"], (), "spans", optional=("span_length", "joints_from", "joints"))
        if set(spans) == {"span_length", "joints_from"}:
            L = _number(spans, "span_length", "spans", "positive", 5.0, 100.0, "m")
            first = check_number(spans["joints_from"], "spans.joints_from", "nonneg")
            joints = np.arange(first, s + 1e-9, L)
        elif set(spans) == {"joints"}:
            joints = np.asarray([check_number(j, f"spans.joints[{k}]", "nonneg")
                                 for k, j in enumerate(spans["joints"])], float)
            if joints.size < 2 or np.any(np.diff(joints) <= 0) or joints[-1] > s:
                raise InputError(f"spans.joints = {show(spans['joints'])} must rise strictly, at least "
                                 f"two, within the route's {s:g} m")
        else:
            raise InputError(f"spans = {show(data['spans'])} must give span_length and joints_from, "
                             "or joints")
        return Route(name=name, segments=tuple(segments), joints=joints, origins=origins, source=source)
    except InputError as exc:
        text = str(exc)
        raise InputError(text if text.startswith(f"{source}: ") else f"{source}: {text}") from None


def load_route(path) -> Route:
    """Read and check a route file (the package's YAML loader); errors name file, key and value."""
    return parse_route(read_yaml(path), source=str(Path(path)))


def _section(route: Route, s):
    """The beam's cross-section at ``s`` (m) in ground axes (x, y horizontal, z up): centreline
    point (m), unit tangent and the section's unit y and z axes (heading, then bank), (..., 3)."""
    psi, phi = route.heading(s), route.bank(s)
    xy = route.position(s)
    zero, one = np.zeros_like(psi), np.ones_like(psi)
    normal = np.stack([-np.sin(psi), np.cos(psi), zero], -1)
    up = np.stack([zero, zero, one], -1)
    c, d = np.cos(phi)[..., None], np.sin(phi)[..., None]
    return (np.stack([xy[..., 0], xy[..., 1], zero], -1), np.stack([np.cos(psi), np.sin(psi), zero], -1),
            c * normal + d * up, c * up - d * normal)


def _contacts(points, axes):
    """``points`` as an (n, 3) array (m) and whether each acts along y (else along z)."""
    points = np.asarray(points, float).reshape(-1, 3)
    if len(axes) != len(points) or not set(axes) <= {"y", "z"}:
        raise InputError(f"axes = {show(list(axes))} must give 'y' or 'z' for each of the {len(points)} points")
    return points, np.array([a == "y" for a in axes])


def beam_offsets(route: Route, s: float, points, axes) -> np.ndarray:
    """Signed distances (m) along each contact's axis ('y' or 'z' of the track frame at ``s``, m)
    from its reference point (x, y, z) (m, (n, 3)) to the beam surface through its own (y, z):
    the side face (axis 'y') or the running surface (axis 'z') swept along the route; Newton on
    B(s', t) = p + Delta e_axis."""
    return beam_geometry(route, s, points, axes)[0]


def beam_geometry(route: Route, s, points, axes):
    """:func:`beam_offsets` and, for each contact, the beam section it touches seen from the
    track frame at ``s``: the unit normal of its surface (the section's y for a side face, z
    for the running surface) and its slip direction (across the rolling direction, in the
    surface: the section's z, or y), as components along the frame's x, y, z ((n, 3) each).
    ``s`` may be an array of G positions: then (G, n), (G, n, 3), (G, n, 3), each position's
    Newton iteration stopped on its own last step, as for that position alone."""
    points, along_y = _contacts(points, axes)
    s_in = np.asarray(s, float)
    s_all = np.atleast_1d(s_in)
    x, y, z = (c[None, :, None] for c in points.T)                                    # 1 x n x 1
    origin, tangent, ey, ez = (v[:, None, :] for v in _section(route, s_all))          # G x 1 x 3
    target = origin + x * tangent + y * ey + z * ez
    side = along_y[None, :, None]
    e_axis = np.where(side, ey, ez)
    unknowns = np.stack(np.broadcast_arrays(s_all[:, None] + x[..., 0], 0.0, 0.0), -1)   # s', t, Delta: G x n x 3
    active = np.ones(s_all.size, bool)
    for _ in range(NEWTON_STEPS):
        u = unknowns[active]
        s1 = u[..., 0]
        if np.any((s1 < 0) | (s1 > route.length)):
            g, k = np.argwhere((s1 < 0) | (s1 > route.length))[0]
            raise InputError(f"{route.source}: the beam under the contact at x = {points[k, 0]:g} m from "
                             f"s = {s_all[active][g]:g} m lies at s' = {s1[g, k]:g} m, outside the route's "
                             f"[0, {route.length:g}] m")
        o1, t1, ey1, ez1 = _section(route, s1)
        line = np.where(side, ez1, ey1)
        arm = y * ey1 + z * ez1 + u[..., 1:2] * line
        spin = route.bank_rate(s1)[..., None] * t1 + route.curvature(s1)[..., None] * np.array([0.0, 0.0, 1.0])
        jacobian = np.stack([t1 + np.cross(spin, arm), line, -e_axis[active]], -1)
        residual = o1 + arm - target[active] - u[..., 2:3] * e_axis[active]
        step = np.linalg.solve(jacobian, -residual[..., None])[..., 0]
        unknowns[active] = u + step
        active[np.flatnonzero(active)[np.abs(step).max(axis=(1, 2)) < NEWTON_TOL]] = False
        if not active.any():
            o1, t1, ey1, ez1 = _section(route, unknowns[..., 0])
            frame = np.stack([tangent, ey, ez], -2)                 # G x 1 x 3 x 3, rows: the frame's axes
            normal = np.einsum("gnk,gjk->gnj", np.where(side, ey1, ez1), frame[:, 0])
            slip = np.einsum("gnk,gjk->gnj", np.where(side, ez1, ey1), frame[:, 0])
            out = unknowns[..., 2], normal, slip
            return tuple(v[0] for v in out) if s_in.ndim == 0 else out
    bad = s_all[active][0]
    raise InputError(f"{route.source}: the beam offsets at s = {bad:g} m did not converge")


def beam_offsets_linear(kappa: float, dkappa: float, bank_rate: float, points, axes) -> np.ndarray:
    """First-order ``beam_offsets`` (m) from curvature (1/m), its rate (1/m^2) and the bank's
    rate (rad/m) at s: along y kappa x^2/2 + dkappa x^3/6 - z bank_rate x; along z y bank_rate x."""
    points, along_y = _contacts(points, axes)
    x, y, z = points.T
    roll = bank_rate * x
    return np.where(along_y, kappa * x**2 / 2 + dkappa * x**3 / 6 - z * roll, y * roll)
