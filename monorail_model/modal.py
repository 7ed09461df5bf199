"""Eigen analysis: undamped and damped modes, their pairing, labels and dt_crit."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from .model import DOF_NAMES, MOTIONS, Model

MOTION_WORDS = {"y": "sway", "z": "bounce", "roll": "roll", "pitch": "pitch", "yaw": "yaw"}


@dataclass
class ModalResult:
    """``frequencies_hz`` undamped, ascending; ``mode_shapes`` (15 x 15) mass-normalised,
    column j is mode j, sign fixed so its largest component is positive;
    ``damped_frequencies_hz`` and ``damping_ratios`` of the state-space mode paired with each
    undamped mode by the modal assurance criterion; ``labels``; ``summary`` table;
    ``dt_crit`` (s) = 2 / omega_max, the central-difference stability limit."""

    frequencies_hz: np.ndarray
    mode_shapes: np.ndarray
    damped_frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    labels: list
    mac: np.ndarray
    energy: np.ndarray
    dt_crit: float

    @property
    def summary(self) -> pd.DataFrame:
        return pd.DataFrame({
            "mode": np.arange(1, 16),
            "label": self.labels,
            "f_undamped_Hz": self.frequencies_hz,
            "f_damped_Hz": self.damped_frequencies_hz,
            "damping_ratio": self.damping_ratios,
            "MAC": self.mac,
        }).set_index("mode")

    def find(self, label: str) -> int:
        """Index of the first mode whose label is ``label``."""
        if label not in self.labels:
            raise KeyError(f"no mode labelled {label!r}; labels: {sorted(set(self.labels))}")
        return self.labels.index(label)


def mac(phi: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """Modal assurance criterion between the columns of ``phi`` and ``psi`` (complex allowed)."""
    num = np.abs(phi.conj().T @ psi) ** 2
    return num / np.outer(np.sum(np.abs(phi) ** 2, 0), np.sum(np.abs(psi) ** 2, 0))


def label_mode(energy: np.ndarray, shape: np.ndarray) -> str:
    """Name a mode from its kinetic-energy fractions per DOF (fixed vocabulary)."""
    E = energy.reshape(3, 5)
    by_body = E.sum(1)
    if by_body[0] >= 0.5:
        motions = _dominant(E[0])
        words = "-".join(MOTION_WORDS[m] for m in motions)
        if motions == ("y", "roll"):
            y, roll = shape[0], shape[2]
            # u_y = y - roll*z vanishes at the roll centre z = y/roll (from the CG):
            # "lower" when the body rolls about a centre below its CG, "upper" above it.
            words = ("lower " if y * roll < 0 else "upper ") + words
        return f"car {words}"
    bogie_E = E[1] + E[2]
    motions = _dominant(bogie_E)
    words = "-".join(MOTION_WORDS[m] for m in motions)
    front, rear = by_body[1], by_body[2]
    if front > 10 * rear:
        return f"front bogie {words}"
    if rear > 10 * front:
        return f"rear bogie {words}"
    k = MOTIONS.index(motions[0])
    phase = "in phase" if shape[5 + k] * shape[10 + k] > 0 else "out of phase"
    return f"bogie {words}, {phase}"


def _dominant(E: np.ndarray) -> tuple:
    """Motions holding at least 20 % of a body's energy, in MOTIONS order; sway and roll,
    which the springs' heights couple, are named together when each holds 5 %."""
    share = E / E.sum()
    picked = tuple(m for m, s in zip(MOTIONS, share) if s >= 0.2)
    y, roll = share[0], share[2]
    if ("y" in picked or "roll" in picked) and min(y, roll) >= 0.05:
        picked = tuple(m for m in MOTIONS if m in picked or m in ("y", "roll"))
    return picked or (MOTIONS[int(np.argmax(share))],)


def modal_analysis(model: Model) -> ModalResult:
    """Undamped modes from K phi = w^2 M phi; damped modes from the state-space eigenproblem."""
    M, C, K = model.M, model.C, model.K
    w2, phi = scipy.linalg.eigh(K, M)
    w = np.sqrt(w2)
    phi = phi * np.sign(phi[np.argmax(np.abs(phi), axis=0), np.arange(15)])
    energy = (np.diag(M)[:, None] * phi**2).T
    energy /= energy.sum(1, keepdims=True)

    A = np.block([[np.zeros((15, 15)), np.eye(15)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam, vec = scipy.linalg.eig(A)
    keep = lam.imag > 0
    lam, vec = lam[keep], vec[:15, keep]
    if lam.size != 15:
        raise ValueError(f"{15 - lam.size} mode(s) are overdamped; damped pairing needs 15 "
                         "oscillatory modes")
    weighted = np.sqrt(np.diag(M))[:, None]
    mac_matrix = mac(weighted * phi, weighted * vec)
    rows, cols = linear_sum_assignment(-mac_matrix)
    order = cols[np.argsort(rows)]
    lam = lam[order]
    return ModalResult(
        frequencies_hz=w / (2 * np.pi),
        mode_shapes=phi,
        damped_frequencies_hz=lam.imag / (2 * np.pi),
        damping_ratios=-lam.real / np.abs(lam),
        labels=[label_mode(energy[j], phi[:, j]) for j in range(15)],
        mac=mac_matrix[np.arange(15), order],
        energy=energy,
        dt_crit=2.0 / w.max(),
    )


def mode_table(result: ModalResult) -> pd.DataFrame:
    """Kinetic-energy fraction (%) of each mode per DOF: rows modes, columns DOFs."""
    return pd.DataFrame(100 * result.energy, columns=DOF_NAMES,
                        index=pd.Index(range(1, 16), name="mode"))

