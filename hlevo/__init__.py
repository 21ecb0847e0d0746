"""hlevo: multi-objective evolutionary design of a battery-powered Hyperloop capsule's propulsion."""

from .config import ConfigError, Experiment, load_experiment
from .model import Evaluation, Simulation, evaluate, simulate

__all__ = ["ConfigError", "Evaluation", "Experiment", "Simulation", "evaluate",
           "load_experiment", "simulate"]
__version__ = "0.1.0"
