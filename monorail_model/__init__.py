"""15-DOF straddle-type monorail car: model, analysis and simulation (SI units)."""
from .model import DOF_NAMES, DOF_UNITS, Model, assemble, build_model, dof_index
from .vehicle import InputError, Vehicle, load_vehicle, validate_vehicle

__all__ = ["DOF_NAMES", "DOF_UNITS", "InputError", "Model", "Vehicle", "assemble",
           "build_model", "dof_index", "load_vehicle", "validate_vehicle"]
from .modal import ModalResult, modal_analysis
from .static import StaticResult, static_response

__all__ += ["ModalResult", "StaticResult", "modal_analysis", "static_response"]
from .energy import energy_balance
from .response import harmonic_components, steady_state
from .scenarios import Scenario, load_scenarios
from .simulate import SimulationResult, critical_time_step, simulate, simulate_scenario
from .spectrum import Spectrum, amplitude_spectrum, spectrum
from .summary import scenario_summary
from .track import SampledProfile, SineProfile, TrackInput, ZeroProfile

__all__ += ["Scenario", "SimulationResult", "Spectrum", "SampledProfile", "SineProfile",
            "TrackInput", "ZeroProfile", "amplitude_spectrum", "critical_time_step",
            "energy_balance", "harmonic_components", "load_scenarios", "scenario_summary",
            "simulate", "simulate_scenario", "spectrum", "steady_state"]
