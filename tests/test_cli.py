"""The command line writes its files, documents itself and reports bad input by key."""
import subprocess
import sys

import pandas as pd
import pytest

from conftest import ROOT


def run(*args):
    return subprocess.run([sys.executable, "-m", "monorail_model", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_simulate_writes_histories_summary_and_plots(tmp_path):
    out = tmp_path / "S1"
    proc = run("simulate", "S1", "--out", str(out), "--duration", "6", "--quiet")
    assert proc.returncode == 0, proc.stderr
    hist = pd.read_csv(out / "time_histories.csv")
    assert len(hist) == 6001 and "car_z [m]" in hist and "car_roll [rad]" in hist
    assert "front.running_tyre.fore.L dynamic force [N]" in hist
    tyres = pd.read_csv(out / "summary_tyres.csv", index_col=0)
    assert len(tyres) == 8 and (tyres["ratio"] < 1).all()
    for name in ("car_body_and_bogies.png", "contact_forces.png", "summary_dofs.csv",
                 "summary_wheels.csv", "summary_frequencies.csv"):
        assert (out / name).stat().st_size > 1000 or name.endswith(".csv")


def test_help_documents_the_options():
    proc = run("simulate", "--help")
    assert proc.returncode == 0
    for word in ("--out", "--vehicle", "--scenarios", "--dt", "--duration"):
        assert word in proc.stdout


@pytest.mark.parametrize("args, message", [
    (("simulate", "S7"), "unknown scenario 'S7'"),
    (("simulate", "S1", "--dt", "0.05"), "stability limit dt_crit"),
    (("simulate", "S1", "--vehicle", "missing.yaml"), "missing.yaml: cannot read the file"),
])
def test_bad_input_exits_with_a_message(tmp_path, args, message):
    proc = run(*args, "--out", str(tmp_path))
    assert proc.returncode == 2 and message in proc.stderr


def test_map_and_optimise_commands(tmp_path):
    proc = run("map", "--out", str(tmp_path / "map"), "--speeds", "20:80:13", "--wavelengths", "2:30:50")
    assert proc.returncode == 0, proc.stderr
    speeds = pd.read_csv(tmp_path / "map" / "speed_map.csv")
    assert len(speeds) == 13 and "random vertical weighted RMS [m/s²]" in speeds
    assert (tmp_path / "map" / "maps.png").stat().st_size > 1000
    proc = run("optimise", "--out", str(tmp_path / "opt"), "--sweep", "2", "--quiet")
    assert proc.returncode == 0, proc.stderr
    text = (tmp_path / "opt" / "optimum.txt").read_text()
    assert "k_asz" in text and "active:" in text
    assert len(pd.read_csv(tmp_path / "opt" / "design_sweep.csv")) == 16
    bad = run("map", "--speeds", "fast", "--out", str(tmp_path / "x"))
    assert bad.returncode == 2 and "start:stop:count" in bad.stderr
