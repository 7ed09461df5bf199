"""Ride comfort: frequency-weighted RMS and VDV (ISO 2631-1), EN 12299's mean comfort
N_MV (simplified method), ISO 2631-1's motion-sickness dose MSDV_z, the band RMS of the
lowest lateral modes, and the Sperling ride index W_z: for a record of sinusoids by its
components (Sperling's own form), for a random response by the band integral of its PSD.

The weightings (Wk, Wd, Wb, Wf, ...) are the standards' analog filters of
:mod:`.weighting`, tested there against their tabulated factors; weighting is applied in the
frequency domain.
"""
from __future__ import annotations


import numpy as np
import scipy.fft

from monorail_model.analysis.weighting import frequency_weighting
from monorail_model.vehicle.schema import InputError

EN12299_BLOCK = 5.0               # s: the 5 s RMS values of the simplified method
EN12299_RECORD = 300.0            # s: at least 5 min (60 blocks)
EN12299_WEIGHTINGS = {"x": "Wd", "y": "Wd", "z": "Wb_EN12299"}
# EN 12299's comfort scale for N_MV, as widely quoted (the standard itself could not be read)
EN12299_SCALE = ((1.0, "very comfortable"), (2.0, "comfortable"), (4.0, "medium"),
                 (5.0, "uncomfortable"), (np.inf, "very uncomfortable"))
LOW_LATERAL_BAND = (0.1, 0.5)     # Hz: the lowest lateral modes, where no standard has a method


def weighted_signal(a, dt: float, kind: str) -> np.ndarray:
    """The frequency-weighted acceleration history (the weighting applied to its FFT)."""
    a = np.asarray(a, float)
    A = scipy.fft.rfft(a)
    f = scipy.fft.rfftfreq(a.size, dt)
    return scipy.fft.irfft(A * frequency_weighting(kind, f), a.size)


def weighted_rms(a, dt: float, kind: str) -> float:
    """Frequency-weighted RMS acceleration (m/s^2), weighting ``kind`` of :mod:`.weighting`."""
    aw = weighted_signal(a, dt, kind)
    return float(np.sqrt(np.mean(aw**2)))


def vdv(a, dt: float, kind: str) -> float:
    """Vibration dose value (m/s^1.75): (integral of a_w^4 dt)^(1/4)."""
    aw = weighted_signal(a, dt, kind)
    return float((np.sum(aw**4) * dt) ** 0.25)


def float_or_array(values):
    """A float for a 0-d result (one PSD or signal), else the array (a batch)."""
    return float(values) if np.ndim(values) == 0 else values


def weighted_rms_from_psd(psd, frequencies_hz, kind: str):
    """Weighted RMS from an acceleration PSD ((m/s^2)^2/Hz): sqrt(integral |W|^2 S df), along
    the last axis (a float for one PSD, an array for a batch)."""
    f = np.asarray(frequencies_hz, float)
    return float_or_array(np.sqrt(np.trapezoid(np.abs(frequency_weighting(kind, f)) ** 2 * psd, f, axis=-1)))


def en12299_nmv(ax, ay, az, dt: float) -> dict:
    """EN 12299's mean comfort, simplified method, at one floor point from its acceleration
    records (m/s^2, at least 300 s): each axis weighted (x, y: Wd; z: the EN 12299 Wb), its
    RMS over consecutive 5 s blocks, the 95th percentile of those, a_XP95, a_YP95, a_ZP95, and
    N_MV = 6 sqrt(a_XP95^2 + a_YP95^2 + a_ZP95^2). Returns the percentiles (m/s^2), N_MV and
    the number of blocks."""
    block = int(round(EN12299_BLOCK / dt))
    records = {"x": ax, "y": ay, "z": az}
    n = min(np.size(r) for r in records.values())
    blocks = n // block
    if blocks * EN12299_BLOCK < EN12299_RECORD - 1e-9:
        raise InputError(f"EN 12299 needs a record of at least {EN12299_RECORD:g} s; "
                         f"this one is {n * dt:g} s")
    out = {}
    for axis, a in records.items():
        aw = weighted_signal(np.asarray(a, float)[:n], dt, EN12299_WEIGHTINGS[axis])
        rms = np.sqrt(np.mean(aw[:blocks * block].reshape(blocks, block) ** 2, axis=1))
        out[f"a_{axis}P95"] = float(np.percentile(rms, 95))
    out["N_MV"] = 6.0 * float(np.sqrt(sum(out[f"a_{a}P95"] ** 2 for a in "xyz")))
    out["blocks"] = blocks
    return out


def en12299_nmv_periodic(ax, ay, az, dt: float, warm_up: float = 30.0) -> dict:
    """:func:`en12299_nmv` of a periodic steady state given by one period's records (m/s^2):
    each repeated for ``warm_up`` (s, discarded) plus 300 s, weighted, its 5 s RMS values'
    95th percentile and N_MV. The repeated record's spectrum lies on the period's harmonics, so
    its weighted record is the weighted period repeated: the weighting is applied to the period
    alone, and the 300 s are read from it cyclically from ``warm_up`` on."""
    n = np.size(az)
    skip = int(round(warm_up / dt))
    block = int(round(EN12299_BLOCK / dt))
    blocks = int(round(EN12299_RECORD / EN12299_BLOCK))
    cyclic = (skip + np.arange(blocks * block)) % n
    out = {}
    for axis, a in {"x": ax, "y": ay, "z": az}.items():
        aw = weighted_signal(np.asarray(a, float), dt, EN12299_WEIGHTINGS[axis])[cyclic]
        rms = np.sqrt(np.mean(aw.reshape(blocks, block) ** 2, axis=1))
        out[f"a_{axis}P95"] = float(np.percentile(rms, 95))
    out["N_MV"] = 6.0 * float(np.sqrt(sum(out[f"a_{a}P95"] ** 2 for a in "xyz")))
    out["blocks"] = blocks
    return out


def en12299_nmv_from_psd(psds: dict, frequencies_hz):
    """The PSD estimate of N_MV from the acceleration PSDs {'x', 'y', 'z': (m/s^2)^2/Hz}:
    the stationary weighted RMS in place of each 95th percentile of 5 s RMS values (the
    percentile lies above it by the 5 s values' scatter, which the time-domain method sees)."""
    sq = sum(weighted_rms_from_psd(psds[a], frequencies_hz, EN12299_WEIGHTINGS[a]) ** 2 for a in "xyz")
    return float_or_array(6.0 * np.sqrt(sq))


def en12299_rating(n_mv: float) -> str:
    """EN 12299's comfort word for a mean comfort index N_MV."""
    return next(word for limit, word in EN12299_SCALE if n_mv < limit)


def msdv(az, dt: float) -> float:
    """ISO 2631-1 motion-sickness dose value MSDV_z = (integral of a_w^2 dt)^(1/2) (m/s^1.5),
    the vertical acceleration weighted by Wf, over the record."""
    aw = weighted_signal(az, dt, "Wf")
    return float(np.sqrt(np.sum(aw**2) * dt))


def msdv_from_psd(psd, frequencies_hz, duration: float):
    """MSDV_z of a stationary vertical response over ``duration`` (s): the Wf-weighted RMS
    times sqrt(duration)."""
    return float_or_array(weighted_rms_from_psd(psd, frequencies_hz, "Wf") * np.sqrt(duration))


def band_rms(a, dt: float, band=LOW_LATERAL_BAND) -> float:
    """RMS (m/s^2) of the part of a record within ``band`` (Hz), unweighted: for the lowest
    lateral modes (0.1-0.5 Hz), below Wd's range of validity and outside any standard's
    method (a labelled measure, not a comfort index)."""
    A = scipy.fft.rfft(np.asarray(a, float))
    f = scipy.fft.rfftfreq(np.size(a), dt)
    A[(f < band[0]) | (f > band[1])] = 0.0
    return float(np.sqrt(np.mean(scipy.fft.irfft(A, np.size(a)) ** 2)))


def band_rms_from_psd(psd, frequencies_hz, band=LOW_LATERAL_BAND):
    """RMS (m/s^2) within ``band`` (Hz) from an acceleration PSD ((m/s^2)^2/Hz)."""
    f = np.asarray(frequencies_hz, float)
    inside = (f >= band[0]) & (f <= band[1])
    return float_or_array(np.sqrt(np.trapezoid(np.where(inside, psd, 0.0), f, axis=-1)))


def sperling_factor(frequencies_hz, direction: str) -> np.ndarray:
    """Sperling's frequency correction F(f): vertical 0.325 f^2 (0.5-5.9 Hz), 400/f^2
    (5.9-20 Hz), 1 above; lateral 0.8 f^2 (0.5-5.4 Hz), 650/f^2 (5.4-26 Hz), 1 above."""
    f = np.asarray(frequencies_hz, float)
    if direction == "vertical":
        lo, lo_c, hi, hi_c = 5.9, 0.325, 20.0, 400.0
    elif direction == "lateral":
        lo, lo_c, hi, hi_c = 5.4, 0.8, 26.0, 650.0
    else:
        raise InputError(f"unknown direction {direction!r} (vertical or lateral)")
    with np.errstate(divide="ignore"):
        return np.where(f < lo, lo_c * f**2, np.where(f < hi, hi_c / np.where(f > 0, f, 1.0) ** 2, 1.0))


def sperling_from_amplitudes(amplitudes, frequencies_hz, direction: str):
    """Wz = (sum_i Wz_i^10)^(1/10), Wz_i = 0.896 (a_i^3 F(f_i) / f_i)^(1/10), with a_i the
    acceleration amplitude of component i in cm/s^2 and f_i > 0, summed along the last axis
    (a float for one spectrum, an array for a batch)."""
    a = 100.0 * np.asarray(amplitudes, float)
    f = np.asarray(frequencies_hz, float)
    keep = f > 0
    terms = np.where(keep, a**3 * sperling_factor(f, direction) / np.where(keep, f, 1.0), 0.0)
    return float_or_array(0.896 * np.sum(terms, axis=-1) ** 0.1)


def sperling(a, dt: float, direction: str) -> float:
    """Sperling ride index of an acceleration history (m/s^2) from its one-sided amplitude
    spectrum (rectangular window: exact for components on the FFT bins)."""
    a = np.asarray(a, float)
    A = np.abs(scipy.fft.rfft(a)) / a.size
    A[1:] *= 2
    return sperling_from_amplitudes(A, scipy.fft.rfftfreq(a.size, dt), direction)


SPERLING_EXPONENT = 0.15        # W_z ~ a^0.3 (a^3 under the 10th root), so W_z = (energy)^0.15
SPERLING_B0 = np.sqrt(2.0) * 0.896 ** (10.0 / 3.0)    # 0.9806: a sinusoid gets its W_z exactly
# Sperling's rating of ride quality by W_z, as tabulated by Garg and Dukkipati (1984); railway
# acceptance codes (e.g. GB 5599) set their own, different limits, which this book does not use
SPERLING_SCALE = ((1.0, "very good"), (2.0, "good"), (3.0, "satisfactory"), (4.0, "acceptable for running"),
                  (4.5, "not acceptable for running"), (5.0, "dangerous"))


def sperling_weighting(frequencies_hz, direction: str) -> np.ndarray:
    """Sperling's weighting for the band-integral form, B(f) = B0 (F(f)/f)^(1/3) with
    B0 = sqrt(2) 0.896^(10/3) = 0.9806 (0 at f = 0): for a single sinusoid of amplitude a,
    (B^2 a^2 / 2)^0.15 is 0.896 (a^3 F / f)^0.1 exactly."""
    f = np.asarray(frequencies_hz, float)
    F = sperling_factor(f, direction)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(f > 0, SPERLING_B0 * np.cbrt(F / np.where(f > 0, f, 1.0)), 0.0)


def sperling_from_psd(psd, frequencies_hz, direction: str):
    """Sperling index of a stationary random response from its one-sided acceleration PSD
    ((m/s^2)^2/Hz): the band-integral form W_z = (integral of B^2 G_a df)^0.15 with G_a in
    (cm/s^2)^2/Hz (trapezoidal rule along the last axis; independent of the grid once the
    PSD is resolved)."""
    f = np.asarray(frequencies_hz, float)
    G = 1e4 * np.asarray(psd, float)
    B2 = sperling_weighting(f, direction) ** 2
    return float_or_array(np.trapezoid(B2 * G, f, axis=-1) ** SPERLING_EXPONENT)


def sperling_random(a, dt: float, direction: str) -> float:
    """Sperling index of a random acceleration record (m/s^2) by the band-integral form on
    its one-sided periodogram (each bin's power B^2 |A_k|^2 / 2, summed); equals
    :func:`sperling` for a single sinusoid on an FFT bin."""
    a = np.asarray(a, float)
    A = np.abs(scipy.fft.rfft(a)) / a.size
    A[1:] *= 2
    f = scipy.fft.rfftfreq(a.size, dt)
    energy = np.sum(sperling_weighting(f, direction) ** 2 * (100.0 * A) ** 2 / 2.0)
    return float(energy ** SPERLING_EXPONENT)


def sperling_rating(wz: float) -> str:
    """Where an index value falls on Sperling's scale: its word at a scale point, "between
    'a' and 'b'" between two, "better than 'very good'" below the first."""
    points = [limit for limit, _ in SPERLING_SCALE]
    words = [word for _, word in SPERLING_SCALE]
    for i, limit in enumerate(points):
        if abs(wz - limit) < 0.05:
            return words[i]
        if wz < limit:
            return f"between '{words[i - 1]}' and '{words[i]}'" if i else f"better than '{words[0]}'"
    return words[-1]


#: EN 12299's comfort on curve transitions, P_CT = max(0, A a_max + B j_max - C) + D r_max^E
#: (% of passengers disturbed; a the lateral acceleration in m/s^2, j its jerk in m/s^3, r the
#: roll rate in degrees per second), for standing and seated passengers. The constants as
#: commonly quoted from EN 12299:2009: not verified against the standard's text here
#: (book/specification.md, "Curves").
PCT_CONSTANTS = {"standing": (28.54, 20.88, 11.1, 0.185, 2.283),
                 "seated": (8.97, 9.68, 5.9, 0.120, 1.626)}
PCT_WINDOW = 1.0            # s: the trailing mean of each signal, and the jerk's span
PCT_AFTER = 1.6             # s: the acceleration's maximum is sought this long after the transition


def trailing_mean(x, dt: float, window: float = PCT_WINDOW) -> np.ndarray:
    """The mean of ``x`` over the ``window`` (s) before each sample (shorter at the start)."""
    x = np.asarray(x, float)
    n = max(int(round(window / dt)), 1)
    c = np.concatenate([[0.0], np.cumsum(x)])
    i = np.arange(1, x.size + 1)
    lo = np.maximum(i - n, 0)
    return (c[i] - c[lo]) / (i - lo)


def en12299_pct(t, ay, roll_rate, t_start: float, t_end: float, passengers: str = "standing") -> dict:
    """P_CT (%) of a curve transition entered at ``t_start`` and left at ``t_end`` (s), from
    the trailing 1 s means of the floor's felt lateral acceleration ``ay`` (m/s^2) and the car
    body's roll rate ``roll_rate`` (rad/s) sampled at ``t`` (s): the largest |mean
    acceleration| from the transition's start to 1.6 s after its end; the jerk, the largest
    |change of the mean over the following 1 s| (per second) for times from 1 s before the
    start to the end; the largest |mean roll rate| (degrees/s) from the start to 1 s after the
    end (the means lag by up to 1 s). This is the book's reading of the standard's windows
    (book/specification.md, "Curves"). Returns those three and P_CT."""
    if passengers not in PCT_CONSTANTS:
        raise InputError(f"passengers = {passengers!r}: 'standing' or 'seated'")
    t = np.asarray(t, float)
    dt = float(t[1] - t[0])
    a = trailing_mean(ay, dt)
    roll = np.degrees(trailing_mean(roll_rate, dt))
    lag = int(round(PCT_WINDOW / dt))
    jerk = np.zeros_like(a)
    jerk[:-lag] = (a[lag:] - a[:-lag]) / PCT_WINDOW

    def peak(x, lo, hi):
        keep = (t >= lo - 1e-9) & (t <= hi + 1e-9)
        return float(np.abs(x[keep]).max()) if keep.any() else 0.0
    acc = peak(a, t_start, t_end + PCT_AFTER)
    jrk = peak(jerk, t_start - PCT_WINDOW, t_end)
    rate = peak(roll, t_start, t_end + PCT_WINDOW)
    A, B, C, D, E = PCT_CONSTANTS[passengers]
    return {"lateral_acceleration": acc, "lateral_jerk": jrk, "roll_rate_deg_s": rate,
            "P_CT": max(0.0, A * acc + B * jrk - C) + D * rate**E}
