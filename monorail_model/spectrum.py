"""One-sided amplitude spectra of simulated responses (scipy.fft, Hann window).

The record after ``t_entry`` is windowed with a Hann window; amplitudes are divided by the
window's sum (coherent gain 0.5, so a factor 2 corrects it) and doubled for the one-sided
spectrum, so a sinusoid on a bin reads its amplitude. A peak between bins is refined from
its two largest bins by the Hann interpolation of Grandke (1983): with
alpha = |X_{k+1}| / |X_k|, the offset is delta = (2 alpha - 1)/(alpha + 1) bins and the
amplitude |X_k| pi delta (1 - delta^2) / sin(pi delta).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.fft
import scipy.signal


@dataclass
class Spectrum:
    """``frequency_hz``, ``amplitude`` (units of the signal); ``resolution_hz`` = 1/T;
    ``peaks`` table (frequency_hz refined, amplitude refined, bin_frequency_hz)."""

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    resolution_hz: float
    peaks: pd.DataFrame
    window: str = "hann"


def amplitude_spectrum(signal, dt: float, n_peaks: int = 5, min_relative: float = 0.02) -> Spectrum:
    """Spectrum of a uniformly sampled ``signal``; lists up to ``n_peaks`` peaks at least
    ``min_relative`` of the largest, strongest first."""
    y = np.asarray(signal, float)
    n = y.size
    if n < 16:
        raise ValueError(f"a spectrum needs at least 16 samples, got {n}")
    w = scipy.signal.get_window("hann", n, fftbins=True)
    X = np.abs(scipy.fft.rfft(y * w)) / w.sum()
    X[1:] *= 2
    f = scipy.fft.rfftfreq(n, dt)
    df = 1.0 / (n * dt)
    idx, _ = scipy.signal.find_peaks(X, height=min_relative * X[1:].max() if n > 2 else 0)
    idx = idx[np.argsort(X[idx])[::-1]][:n_peaks]
    rows = []
    for k in idx:
        right = X[k + 1] >= X[k - 1]
        alpha = (X[k + 1] if right else X[k - 1]) / X[k]
        delta = (2 * alpha - 1) / (alpha + 1)
        amp = X[k] * (np.pi * delta * (1 - delta**2) / np.sin(np.pi * delta) if delta > 1e-9 else 1.0)
        rows.append({"frequency_hz": f[k] + (delta if right else -delta) * df,
                     "amplitude": amp, "bin_frequency_hz": f[k]})
    peaks = pd.DataFrame(rows, columns=["frequency_hz", "amplitude", "bin_frequency_hz"])
    return Spectrum(f, X, df, peaks)


def spectrum(result, dof: str, quantity: str = "acceleration", n_peaks: int = 5) -> Spectrum:
    """Spectrum of one DOF of a :class:`~monorail_model.simulate.SimulationResult`, using
    the record from ``t_entry`` on (the whole car on the irregular section)."""
    y = result.dof(dof, quantity)
    keep = result.t >= result.t_entry
    return amplitude_spectrum(y[keep], result.dt, n_peaks=n_peaks)
