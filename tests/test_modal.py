"""Eigen analysis: the generalized eigenproblem against its definition, damped/undamped
pairing, symmetric front/rear pairs, labels, the stability limit."""
import numpy as np
import pytest

import monorail_model as mm
from monorail_model.modal import mac


@pytest.fixture(scope="module")
def modal(models):
    return {lc: mm.modal_analysis(m) for lc, m in models.items()}


def test_modes_solve_the_eigenproblem_and_are_mass_normalised(models, modal):
    for lc, res in modal.items():
        M, K, phi = models[lc].M, models[lc].K, res.mode_shapes
        w2 = (2 * np.pi * res.frequencies_hz) ** 2
        np.testing.assert_allclose(K @ phi, M @ phi * w2, atol=1e-6 * np.abs(K).max())
        np.testing.assert_allclose(phi.T @ M @ phi, np.eye(15), atol=1e-10)
        assert np.all(np.diff(res.frequencies_hz) >= 0)
        assert np.all(phi[np.argmax(np.abs(phi), 0), range(15)] > 0)


def test_damped_modes_are_eigenvalues_of_the_state_matrix(models, modal):
    """Each (f_d, zeta) gives lambda = -zeta w + i w sqrt(1-zeta^2) with det(lambda^2 M +
    lambda C + K) = 0: the smallest singular value of the quadratic pencil vanishes."""
    model, res = models["AW2"], modal["AW2"]
    for fd, z in zip(res.damped_frequencies_hz, res.damping_ratios):
        wd = 2 * np.pi * fd
        lam = complex(-z * wd / np.sqrt(1 - z**2), wd)
        P = lam**2 * model.M + lam * model.C + model.K
        s = np.linalg.svd(P, compute_uv=False)
        assert s[-1] < 1e-9 * s[0]


def test_pairing_by_mac_and_labels(modal):
    for res in modal.values():
        assert res.mac.min() > 0.9
        assert len(set(res.labels)) == 15 - 2     # two bogie sway-roll pairs share a name
        assert res.labels[0] == "car lower sway-roll"


def test_symmetric_car_has_front_rear_bogie_pairs(modal):
    res = modal["AW2"]
    bogie = [j for j, l in enumerate(res.labels) if l.startswith("bogie")]
    assert len(bogie) == 10
    for j in bogie[::2]:
        a, b = res.labels[j], res.labels[j + 1]
        assert a.split(",")[0] == b.split(",")[0] and {a[-8:], b[-8:]} == {"in phase", "of phase"}
        assert res.frequencies_hz[j + 1] - res.frequencies_hz[j] < 0.01 * res.frequencies_hz[j]


def test_lowest_mode_is_the_lightly_damped_lower_sway_roll(modal):
    """Spec Section 6: about 0.35-0.45 Hz and 2.5-3 % damping (empty car; the payload,
    raising the CG and the roll inertia, lowers both)."""
    assert 0.35 <= modal["AW0"].frequencies_hz[0] <= 0.46
    f = [modal[lc].frequencies_hz[0] for lc in ("AW0", "AW1", "AW2", "AW3")]
    assert np.all(np.diff(f) < 0)
    for res in modal.values():
        assert 0.02 <= res.damping_ratios[0] <= 0.035
        assert res.damping_ratios[0] == res.damping_ratios.min()


def test_dt_crit_is_two_over_omega_max(models, modal):
    w_max = np.sqrt(np.linalg.eigvals(np.linalg.solve(models["AW0"].M, models["AW0"].K)).real.max())
    assert modal["AW0"].dt_crit == pytest.approx(2 / w_max, rel=1e-10)


def test_mac_of_identical_and_orthogonal_vectors():
    e = np.eye(3)
    np.testing.assert_allclose(mac(e, e), np.eye(3))
    np.testing.assert_allclose(mac(e[:, :1], 2j * e[:, :1]), [[1.0]])


def test_summary_interface(modal):
    s = modal["AW2"].summary
    assert list(s.columns) == ["label", "f_undamped_Hz", "f_damped_Hz", "damping_ratio", "MAC"]
    assert len(s) == 15
