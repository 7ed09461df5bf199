"""Track scenarios (spec Section 5): loading and validating ``data/scenarios.yaml``."""
from __future__ import annotations

from dataclasses import dataclass

from .track import SineProfile
from .vehicle import InputError, check_number, read_yaml

SIMULATION_KEYS = ("duration", "time_step", "lead_in")
SCENARIO_KEYS = ("title", "track", "load_case", "speed_kmh", "vertical", "lateral")


@dataclass(frozen=True)
class Scenario:
    """A sinusoidal track run: load case, speed (km/h), vertical and lateral profiles, and
    the simulation defaults (s, s, m)."""

    name: str
    title: str
    track: str
    load_case: str
    speed_kmh: float
    vertical: SineProfile
    lateral: SineProfile
    duration: float = 20.0
    time_step: float = 0.001
    lead_in: float = 5.0

    @property
    def speed(self) -> float:
        """Speed V in m/s."""
        return self.speed_kmh / 3.6

    @property
    def excitation_hz(self) -> dict:
        """Excitation frequencies V / lambda (Hz) of the two irregularities."""
        return {"vertical": self.speed / self.vertical.wavelength,
                "lateral": self.speed / self.lateral.wavelength}


def _check_keys(data, keys, where: str) -> dict:
    """``data`` must be a mapping holding exactly ``keys``."""
    prefix = f"{where}." if where else ""
    if not isinstance(data, dict):
        raise InputError(f"{where or 'top level'} must be a mapping with {', '.join(keys)}")
    for key in keys:
        if key not in data:
            raise InputError(f"missing key {prefix}{key}")
    unknown = sorted(set(map(str, data)) - set(keys))
    if unknown:
        raise InputError(f"unknown key {prefix}{unknown[0]}")
    return data


def _profile(data, where: str) -> SineProfile:
    _check_keys(data, ("amplitude", "wavelength"), where)
    return SineProfile(check_number(data["amplitude"], f"{where}.amplitude", "nonneg"),
                       check_number(data["wavelength"], f"{where}.wavelength", "positive"))


def parse_scenarios(data, source: str = "<dict>") -> dict:
    """Validate a scenarios mapping; return ``{name: Scenario}``."""
    try:
        _check_keys(data, ("simulation", "scenarios"), "")
        sim = _check_keys(data["simulation"], SIMULATION_KEYS, "simulation")
        defaults = {"duration": check_number(sim["duration"], "simulation.duration", "positive"),
                    "time_step": check_number(sim["time_step"], "simulation.time_step", "positive"),
                    "lead_in": check_number(sim["lead_in"], "simulation.lead_in", "nonneg")}
        if not isinstance(data["scenarios"], dict) or not data["scenarios"]:
            raise InputError("scenarios must be a non-empty mapping")
        out = {}
        for name, sc in data["scenarios"].items():
            where = f"scenarios.{name}"
            _check_keys(sc, SCENARIO_KEYS, where)
            out[str(name)] = Scenario(
                name=str(name), title=str(sc["title"]), track=str(sc["track"]),
                load_case=str(sc["load_case"]),
                speed_kmh=check_number(sc["speed_kmh"], f"{where}.speed_kmh", "positive"),
                vertical=_profile(sc["vertical"], f"{where}.vertical"),
                lateral=_profile(sc["lateral"], f"{where}.lateral"), **defaults)
        return out
    except InputError as exc:
        raise InputError(f"{source}: {exc}") from None


def load_scenarios(path="data/scenarios.yaml") -> dict:
    """Read a scenarios file with ``yaml.safe_load``; return ``{name: Scenario}``."""
    return parse_scenarios(read_yaml(path), source=str(path))


def get_scenario(scenarios: dict, name: str) -> Scenario:
    """Look a scenario up by name, with an error listing the known names."""
    try:
        return scenarios[name]
    except KeyError:
        raise InputError(f"unknown scenario {name!r} (known: {', '.join(scenarios)})") from None
