"""Per-scenario summary tables: peaks and RMS, tyre and wheel loads, dominant frequencies."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .modal import modal_analysis
from .model import DOF_NAMES, DOF_UNITS
from .spectrum import spectrum


def _rms(y):
    return np.sqrt(np.mean(y**2, axis=0))


def dof_table(result) -> pd.DataFrame:
    """Peak |x| over the whole run (the entry transient included) and RMS after t_entry,
    of displacement and acceleration, per DOF (SI units in the column names)."""
    after = result.t >= result.t_entry
    return pd.DataFrame({
        "unit": DOF_UNITS,
        "peak displacement": np.abs(result.x).max(0),
        "RMS displacement": _rms(result.x[after]),
        "peak acceleration [unit/s^2]": np.abs(result.a).max(0),
        "RMS acceleration [unit/s^2]": _rms(result.a[after]),
    }, index=pd.Index(DOF_NAMES, name="DOF"))


def tyre_table(result) -> pd.DataFrame:
    """Running tyres: static load, peak dynamic load and their ratio; a ratio over 1 means
    the tyre would lift off (the linear model cannot show it, so it is flagged)."""
    rows = []
    for j, (name, typ) in enumerate(zip(result.contact_names, result.contact_types)):
        if typ != "running_tyre":
            continue
        peak = np.abs(result.contact_force[:, j]).max()
        static = result.static_force[j]
        rows.append({"tyre": name, "static load [kN]": static / 1e3,
                     "peak dynamic load [kN]": peak / 1e3, "ratio": peak / static,
                     "lift-off": bool(peak > static)})
    return pd.DataFrame(rows).set_index("tyre")


def wheel_table(result) -> pd.DataFrame:
    """Guide and stabilizing wheels: peak dynamic force (kN; their preload is not modelled)."""
    rows = [{"wheel": name, "type": typ,
             "peak dynamic force [kN]": np.abs(result.contact_force[:, j]).max() / 1e3}
            for j, (name, typ) in enumerate(zip(result.contact_names, result.contact_types))
            if typ != "running_tyre"]
    return pd.DataFrame(rows).set_index("wheel")


def frequency_table(result, modal=None, quantity: str = "displacement") -> pd.DataFrame:
    """Dominant spectral peak of each DOF against the excitation frequencies V/lambda and
    the nearest undamped natural frequency among the modes in which that DOF holds at
    least 5 % of the kinetic energy."""
    modal = modal_analysis(result.model) if modal is None else modal
    exc = result.scenario.excitation_hz if result.scenario is not None else {}
    rows = []
    for i, name in enumerate(DOF_NAMES):
        sp = spectrum(result, name, quantity)
        f = sp.peaks.frequency_hz.iloc[0] if len(sp.peaks) else np.nan
        distance = np.where(modal.energy[:, i] >= 0.05, np.abs(modal.frequencies_hz - f), np.inf)
        j = int(np.argmin(distance))
        rows.append({"DOF": name, "dominant [Hz]": f,
                     **{f"{k} V/lambda [Hz]": v for k, v in exc.items()},
                     "nearest natural [Hz]": modal.frequencies_hz[j],
                     "nearest mode": modal.labels[j],
                     "resolution [Hz]": sp.resolution_hz})
    return pd.DataFrame(rows).set_index("DOF")


def scenario_summary(result, modal=None) -> dict:
    """All summary tables of one run: ``dofs``, ``tyres``, ``wheels``, ``frequencies``."""
    return {"dofs": dof_table(result), "tyres": tyre_table(result),
            "wheels": wheel_table(result), "frequencies": frequency_table(result, modal)}
