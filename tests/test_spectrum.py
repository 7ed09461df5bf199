"""FFT: synthetic signals with components between bins recover frequency and amplitude."""
import numpy as np
import pytest

import monorail_model as mm


@pytest.mark.parametrize("seed", range(5))
def test_components_between_bins(seed):
    rng = np.random.default_rng(seed)
    dt, n = 1e-3, 18000
    t = np.arange(n) * dt
    df = 1 / (n * dt)
    f = np.array([0.4, 1.3, 6.0]) + rng.uniform(0.2, 0.8, 3) * df     # off the bins
    amp = np.array([1.0, 0.5, 0.2])
    y = sum(a * np.sin(2 * np.pi * fk * t + rng.uniform(0, 6)) for a, fk in zip(amp, f))
    sp = mm.amplitude_spectrum(y, dt, n_peaks=3)
    assert sp.resolution_hz == pytest.approx(df)
    peaks = sp.peaks.sort_values("frequency_hz")
    np.testing.assert_allclose(peaks.frequency_hz, f, atol=df)          # within one bin
    np.testing.assert_allclose(peaks.amplitude, amp, rtol=0.01)          # within 1 %
    np.testing.assert_allclose(peaks.frequency_hz, f, atol=0.05 * df)    # refined: 5 % of a bin


def test_on_bin_sinusoid_reads_its_amplitude():
    dt, n = 1e-2, 1000
    t = np.arange(n) * dt
    sp = mm.amplitude_spectrum(2.5 * np.cos(2 * np.pi * 10 / (n * dt) * t), dt)
    k = np.argmax(sp.amplitude)
    assert sp.amplitude[k] == pytest.approx(2.5, rel=1e-9)
    assert sp.peaks.amplitude.iloc[0] == pytest.approx(2.5, rel=1e-9)


def test_scenario_spectrum_shows_the_excitation():
    result = mm.simulate_scenario("data/vehicles/reference.yaml", "S2", scenarios="data/scenarios.yaml")
    sp = mm.spectrum(result, "car_z", "acceleration")
    f_exc = result.scenario.excitation_hz["vertical"]
    assert abs(sp.peaks.frequency_hz.iloc[0] - f_exc) < sp.resolution_hz
    assert sp.frequency_hz.size == (result.t >= result.t_entry).sum() // 2 + 1
