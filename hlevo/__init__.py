"""hlevo: multi-objective evolutionary design of a battery-powered Hyperloop capsule's propulsion."""

from .config import ConfigError, Experiment, load_experiment
from .model import Evaluation, Simulation, evaluate, simulate
from .store import Run, load_run

__all__ = ["ConfigError", "Evaluation", "Experiment", "Run", "Simulation", "evaluate",
           "load_experiment", "load_run", "simulate"]
__version__ = "0.1.0"
