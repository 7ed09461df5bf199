"""The report command re-runs the whole book for another vehicle without touching the
committed notebooks, and refuses an invalid vehicle before any chapter runs."""
import hashlib
import re
import subprocess
import sys

from conftest import ROOT


def digest():
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((ROOT / "book").glob("*.ipynb"))}


def run(*args):
    return subprocess.run([sys.executable, "-m", "monorail_model", "report", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=900)


def test_report_for_a_second_vehicle(tmp_path):
    before = digest()
    proc = run("--vehicle", "data/vehicles/heavy.yaml", "--out", str(tmp_path), "--no-pdf", "--quiet")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert digest() == before                               # committed notebooks untouched
    html = tmp_path / "_build" / "html"
    intro = (html / "book" / "00_introduction.html").read_text()
    assert "Heavier car with stiffer air springs" in intro
    text = re.sub(r"<[^>]+>", "", intro)
    assert re.search(r"the empty car weighs\s+18 t", text)     # 13.5 + 2 x 2.25 t, not 15 t
    for chapter in ("05_static_eigen", "06_simulation", "07_fft"):
        assert (html / "book" / f"{chapter}.html").exists()
    executed = (tmp_path / "source" / "book" / "02_parameters.ipynb").read_text()
    assert "heavy.yaml" in executed and "injected-parameters" in executed


def test_invalid_vehicle_stops_before_any_chapter(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "data" / "vehicles" / "reference.yaml").read_text()
                   .replace("mass: 10500.0", "mass: -10500.0"))
    proc = run("--vehicle", str(bad), "--out", str(tmp_path / "out"), "--no-pdf")
    assert proc.returncode == 2
    assert "bad.yaml: car_body.mass = -10500.0 must be positive" in proc.stderr
    assert not (tmp_path / "out" / "source" / "book").exists()
