"""hlevo: multi-objective evolutionary design of a battery-powered Hyperloop capsule's propulsion.

Its packages are layers, each importing only those below it: :mod:`hlevo.physics`,
:mod:`hlevo.problem` (what is asked), :mod:`hlevo.model` (the forward model),
:mod:`hlevo.search` (NSGA-II, the edge stage), :mod:`hlevo.references` (the gradient
methods), :mod:`hlevo.runs` (run folders, as data), :mod:`hlevo.review` (figures, reports,
pages), :mod:`hlevo.studies` (many runs), then :mod:`hlevo.api` and :mod:`hlevo.cli`.
docs/architecture.md says what flows between them; ``tests/test_architecture.py`` checks
every import against the order written there.

``import hlevo`` loads NumPy, pandas and Numba only; pymoo, matplotlib and CasADi load
with the search, the figures and the gradient references.
"""

from .api import run
from .model.forward import Evaluation, Simulation, evaluate, simulate
from .problem.config import Experiment, load_experiment
from .problem.schema import ConfigError, UserError
from .runs.folder import Run, load_run

__all__ = ["ConfigError", "Evaluation", "Experiment", "Run", "Simulation", "evaluate",
           "load_experiment", "load_run", "run", "simulate", "UserError"]
__version__ = "0.1.0"
