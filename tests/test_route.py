"""Route geometry: curvature, cant and signed bank per segment and their rates, the heading's
closed form, the centreline against the circle and the clothoid (Fresnel integrals), the joints,
refused files, and the beam's offsets under a car's contacts (exact and first-order)."""
import math

import numpy as np
import pytest
import scipy.optimize
import scipy.special
import yaml

import monorail_model as mm
from monorail_model.track.route import beam_offsets, beam_offsets_linear, load_route, parse_route

from conftest import ROOT

FILE = ROOT / "data" / "routes" / "s_curve.yaml"


@pytest.fixture(scope="module")
def route():
    return load_route(FILE)


def test_curvature_and_cant_per_segment(route):
    """Straights 0; arcs 1/R and their cant; transitions linear between their neighbours."""
    assert route.length == pytest.approx(420.0)
    assert route.curvature(30.0) == 0 and route.cant(30.0) == 0
    assert route.curvature(140.0) == pytest.approx(1 / 100) and route.cant(140.0) == pytest.approx(math.radians(6))
    assert route.curvature(80.0) == pytest.approx(0.5 / 100)                 # half-way along the entry
    assert route.cant(80.0) == pytest.approx(math.radians(3))
    assert route.curvature(300.0) == pytest.approx(-1 / 200) and route.cant(300.0) == pytest.approx(math.radians(4))
    s = np.linspace(0, route.length, 2001)
    steepest = (1 / 100) / 40.0                                             # the entry transition's slope
    assert np.abs(np.diff(route.curvature(s))).max() <= 1.001 * steepest * np.diff(s)[0]   # no jumps


def test_heading_is_the_integral_of_curvature(route):
    """psi(s) = integral of kappa: through the entry transition kappa/2 times its length, through
    the arc L/R, and by the trapezoidal rule on a fine grid everywhere."""
    assert route.heading(100.0) == pytest.approx(40.0 * (1 / 100) / 2)
    assert route.heading(180.0) == pytest.approx(0.2 + 80.0 / 100)
    s = np.linspace(0, route.length, 40001)
    psi = np.concatenate([[0], np.cumsum(0.5 * (route.curvature(s[1:]) + route.curvature(s[:-1])) * np.diff(s))])
    assert np.abs(route.heading(s) - psi).max() < 1e-8


def test_centreline_of_an_arc_is_a_circle(route):
    """From the arc's start, the centreline keeps the distance R from the curve's centre."""
    start, psi0 = route.position(100.0), route.heading(100.0)
    centre = start + 100.0 * np.array([-math.sin(psi0), math.cos(psi0)])
    for s in np.linspace(100.0, 180.0, 9):
        assert np.linalg.norm(route.position(s) - centre) == pytest.approx(100.0, abs=1e-9)


def test_centreline_of_a_transition_is_a_clothoid(route):
    """From straight to 1/R over L, heading 0 at its start: x + i y = integral of exp(i a u^2),
    a = kappa1 / (2 L), i.e. Fresnel's integrals."""
    L, k1 = 40.0, 1 / 100
    a = k1 / (2 * L)
    for u in (10.0, 25.0, 40.0):
        z = u * math.sqrt(2 * a / math.pi)
        S, C = scipy.special.fresnel(z)
        expect = np.array([C, S]) * math.sqrt(math.pi / (2 * a))
        assert route.position(60.0 + u) - route.position(60.0) == pytest.approx(expect, abs=1e-9)


def test_joints_every_span(route):
    assert route.joints[0] == 0 and np.allclose(np.diff(route.joints), 28.0)
    k, into = route.spans(np.array([27.0, 29.0]))
    assert list(k) == [0, 1] and into == pytest.approx([27.0, 1.0])


def edited(change):
    data = yaml.safe_load(FILE.read_text())
    change(data)
    return data


@pytest.mark.parametrize("change, words", [
    (lambda d: d["segments"][2].update(type="spiral"), "segments[2].type = 'spiral' must be one of"),
    (lambda d: d["segments"][2].update(radius=5.0), "segments[2].radius = 5.0 is outside"),
    (lambda d: d["segments"][2].update(cant_deg=25.0), "segments[2].cant_deg = 25.0 is outside"),
    (lambda d: d["segments"][2].update(length=-3.0), "segments[2].length = -3.0"),
    (lambda d: d["segments"].pop(1), "segments[1]: its curvature or cant jumps"),
    (lambda d: d["segments"].insert(0, {"type": "transition", "length": 10.0}), "segments[0]: a transition needs"),
    (lambda d: d["segments"][2].update(speed=3), "unknown key segments[2].speed"),
    (lambda d: d.update(spans={"joints": [0.0, 500.0]}), "spans.joints"),
    (lambda d: d.update(spans={"span_length": 28.0}), "spans = "),
    (lambda d: d.pop("name"), "missing key name"),
])
def test_bad_routes_are_refused_by_key(change, words):
    with pytest.raises(mm.InputError, match=r"^<dict>: ") as err:
        parse_route(edited(change))
    assert words in str(err.value)


def dict_route(*segments):
    """A route from (type, length[, radius, cant_deg]) tuples, spans of 28 m."""
    keys = ("type", "length", "radius", "cant_deg")
    return parse_route({"name": "test", "segments": [dict(zip(keys, seg)) for seg in segments],
                        "spans": {"span_length": 28.0, "joints_from": 0.0}})


TYRES = np.array([[4.8, 0.35, 0.0], [-4.8, -0.35, 0.0]])                  # m, act along z
GUIDES = np.array([[4.8, 0.35, -0.35], [-4.8, -0.35, -0.35], [4.8, -0.35, -0.35]])   # along y
POINTS, AXES = np.vstack([TYRES, GUIDES]), ["z"] * 2 + ["y"] * 3


def test_bank_sign_and_continuity(route):
    """bank = -sign(kappa) x cant: the left curve's canted beam has its left side down, the right
    curve's up; 0 on straights; continuous along the route, and linear from one hand's bank to
    the other's over a transition between opposite arcs (where the cant is not)."""
    assert route.bank(30.0) == 0 and route.bank(140.0) == pytest.approx(-math.radians(6))
    assert route.bank(80.0) == pytest.approx(-math.radians(3))
    assert route.bank(300.0) == pytest.approx(math.radians(4))
    s = np.linspace(0, route.length, 4201)
    assert np.abs(np.diff(route.bank(s))).max() <= 1.001 * math.radians(6) / 40.0 * np.diff(s)[0]
    s_arcs = dict_route(("arc", 50.0, 100.0, 6.0), ("transition", 40.0), ("arc", 50.0, -200.0, 4.0))
    assert s_arcs.bank(np.array([50.0, 70.0, 90.0])) == pytest.approx(np.radians([-6.0, -1.0, 4.0]))
    assert s_arcs.cant(70.0) == pytest.approx(math.radians(5.0))
    fine = np.linspace(0, s_arcs.length, 1401)
    assert np.abs(np.diff(s_arcs.bank(fine))).max() <= 1.001 * math.radians(10) / 40.0 * np.diff(fine)[0]


def test_rates_are_finite_differences(route):
    """curvature_rate (1/m^2) and bank_rate (rad/m) equal central differences of curvature and
    bank in the middle of every segment (0 on straights and arcs)."""
    h = 1e-3
    for seg in route.segments:
        s = seg.start + seg.length / 2
        assert route.curvature_rate(s) == pytest.approx((route.curvature(s + h) - route.curvature(s - h)) / (2 * h),
                                                        abs=1e-12)
        assert route.bank_rate(s) == pytest.approx((route.bank(s + h) - route.bank(s - h)) / (2 * h), abs=1e-10)
    assert route.curvature_rate(140.0) == 0 and route.bank_rate(140.0) == 0
    assert route.bank_rate(80.0) == pytest.approx(-math.radians(6) / 40.0)


def test_beam_offsets_vanish_on_a_straight():
    """On a straight route every contact's reference point lies on its beam surface: Delta = 0 exactly."""
    assert np.all(beam_offsets(dict_route(("straight", 100.0)), 50.0, POINTS, AXES) == 0)


@pytest.mark.parametrize("radius", [100.0, -100.0])
def test_beam_offsets_on_an_unbanked_arc_are_the_circle(radius):
    """Without cant, a side face at lateral y is the circle of radius R - y about the curve's centre
    (0, R) (m, in the track frame): Delta = (R - y) - sign(R) sqrt((R - y)^2 - x^2), to 1e-12 m;
    the running surface stays level (Delta = 0)."""
    curve = dict_route(("straight", 20.0), ("transition", 20.0), ("arc", 80.0, radius, 0.0))
    x, y = GUIDES[:, 0], GUIDES[:, 1]
    circle = (radius - y) - math.copysign(1.0, radius) * np.sqrt((radius - y) ** 2 - x**2)
    delta = beam_offsets(curve, 80.0, POINTS, AXES)
    assert np.abs(delta[2:] - circle).max() < 1e-12 and np.abs(delta[:2]).max() < 1e-12


def by_hand(radius, bank, point, axis):
    """Delta (m) on an arc of constant bank, built in the yawed-only frame at s: a point at
    horizontal distance rho from the curve's vertical axis and height v has section coordinates
    (eta, zeta) = rotation by -bank of (R - rho, v); find Delta putting the contact's coordinate
    across its axis (zeta for 'z', eta for 'y') back to its own."""
    x, y, z = point
    c, d = math.cos(bank), math.sin(bank)
    e = np.array([c, d]) if axis == "y" else np.array([-d, c])         # the axis in (lateral, up)

    def miss(delta):
        lateral, v = np.array([y * c - z * d, y * d + z * c]) + delta * e
        h = radius - math.hypot(x, radius - lateral)
        eta, zeta = h * c + v * d, -h * d + v * c
        return zeta - z if axis == "z" else eta - y

    return scipy.optimize.brentq(miss, -0.5, 0.5, xtol=1e-15)


def test_beam_offsets_on_a_canted_arc_by_hand(route):
    """On the S-curve's left arc (R 100 m, cant 6 degrees, bank -6 degrees) the offsets of the
    running tyres (along z) and of the side faces at z = -0.35 m (along y) match the
    construction by hand with the circle and the rotation, to 1e-12 m."""
    expect = [by_hand(100.0, -math.radians(6), p, a) for p, a in zip(POINTS, AXES)]
    assert beam_offsets(route, 140.0, POINTS, AXES) == pytest.approx(expect, abs=1e-12)


def test_beam_geometry_at_many_positions_is_each_position_alone(route):
    """beam_geometry over an array of positions (one Newton iteration per position, stopped
    on its own step) gives what each position alone gives: offsets, normals and slip
    directions to 1e-15 (m or unit vectors), on straights, transitions and both arcs; and the
    route's vectorised heading and centreline equal each segment's own formula."""
    from monorail_model.track.route import _integrate, beam_geometry
    s = np.linspace(5.0, route.length - 5.0, 37)
    many = beam_geometry(route, s, POINTS, AXES)
    for k, sk in enumerate(s):
        for got, alone in zip(many, beam_geometry(route, sk, POINTS, AXES)):
            assert np.abs(got[k] - alone).max() <= 1e-15
    _, i, u = route._where(s)
    by_segment = np.array([route.origins[j] + _integrate(route.segments[j], uj) for j, uj in zip(i, u)])
    assert np.abs(route.position(s) - by_segment).max() <= 1e-12
    assert np.array_equal(route.heading(s), [route.segments[j].heading(uj) for j, uj in zip(i, u)])


def test_linear_offsets_are_first_order():
    """On a transition of a route scaled by eps (radius 100/eps m, cant 6 eps degrees), the exact
    offsets minus the first-order form fall as eps^2: halving eps divides them by about 4."""
    def error(eps):
        curve = dict_route(("straight", 50.0), ("transition", 40.0), ("arc", 50.0, 100.0 / eps, 6.0 * eps))
        s = 70.0
        linear = beam_offsets_linear(curve.curvature(s), curve.curvature_rate(s), curve.bank_rate(s), POINTS, AXES)
        return np.abs(beam_offsets(curve, s, POINTS, AXES) - linear)

    ratio = error(0.25) / error(0.125)
    assert np.all((ratio > 3) & (ratio < 5)), ratio


def test_beam_offsets_refuse_contacts_off_the_route(route):
    """A contact whose beam section would lie before the route's start is refused, naming s."""
    with pytest.raises(mm.InputError, match=r"s = 2 m lies at s' = -2.8 m"):
        beam_offsets(route, 2.0, POINTS, AXES)
