"""``python -m monorail_model report``: the whole book re-run for another vehicle.

The chapters are copied into the output folder, executed there with papermill (their
``parameters`` cells get the vehicle and scenario files), and built with Jupyter Book into
``OUT/_build/html`` (and ``OUT/_build/latex`` when XeLaTeX is installed). The committed
notebooks are not touched. An invalid vehicle stops the report before any chapter runs.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import yaml

from .book import repo_root
from .scenarios import load_scenarios
from .vehicle import InputError, load_vehicle


def chapters(toc: dict) -> list:
    return [toc["root"]] + [c["file"] for part in toc["parts"] for c in part["chapters"]]


def build_report(vehicle_file, out, scenario_file="data/scenarios.yaml", pdf=None, progress=None) -> Path:
    """Execute every chapter for ``vehicle_file`` and build its book in ``out``; returns the
    HTML index. ``pdf``: True, False or None (when xelatex is on the PATH)."""
    import papermill

    vehicle_file, scenario_file = Path(vehicle_file).resolve(), Path(scenario_file).resolve()
    vehicle = load_vehicle(vehicle_file)            # validation errors stop here
    scenarios = load_scenarios(scenario_file)
    for sc in scenarios.values():                    # every scenario's load case must exist
        if sc.load_case not in vehicle["load_cases"]:
            raise InputError(f"{vehicle_file}: scenario {sc.name} needs load case {sc.load_case!r}, "
                             f"which load_cases lacks ({', '.join(vehicle['load_cases'])})")
    root, out = repo_root(), Path(out).resolve()
    src = out / "source"
    if src.exists():
        shutil.rmtree(src)
    (src / "book").mkdir(parents=True)
    for name in ("_toc.yml",):
        shutil.copy(root / name, src / name)
    config = yaml.safe_load((root / "_config.yml").read_text())
    config["title"] = f"{config['title']}: {vehicle.name}"
    config["execute"]["execute_notebooks"] = "off"    # executed below, with the parameters
    assets = root / "_assets"
    if assets.is_dir():
        shutil.copytree(assets, src / "_assets")
    else:
        config["sphinx"]["config"].pop("mathjax_path", None)
        config["sphinx"]["config"].pop("html_static_path", None)
    (src / "_config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    for path in (root / "book").iterdir():
        if path.suffix in (".md", ".bib", ".cfg"):
            shutil.copy(path, src / "book" / path.name)
    toc = yaml.safe_load((root / "_toc.yml").read_text())
    for chapter in chapters(toc):
        nb = root / f"{chapter}.ipynb"
        if not nb.exists():
            continue
        if progress:
            progress(chapter)
        papermill.execute_notebook(
            str(nb), str(src / f"{chapter}.ipynb"), cwd=str(src / "book"), kernel_name="python3",
            parameters={"vehicle_file": str(vehicle_file), "scenario_file": str(scenario_file)},
            progress_bar=False, log_output=False)
    jb = shutil.which("jupyter-book", path=str(Path(sys.executable).parent)) or shutil.which("jupyter-book")
    if jb is None:
        raise RuntimeError("jupyter-book is not installed: pip install -r environment.txt")
    build = [jb, "build", "--all", "-W", "-n", "--keep-going",
             "--path-output", str(out), str(src)]
    subprocess.run(build, check=True, stdout=subprocess.DEVNULL)
    if pdf or (pdf is None and shutil.which("xelatex")):
        subprocess.run(build[:-2] + ["--builder", "pdflatex", "--path-output", str(out), str(src)],
                       check=True, stdout=subprocess.DEVNULL)
    return out / "_build" / "html" / "index.html"
