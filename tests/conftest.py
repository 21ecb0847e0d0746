from pathlib import Path

import numpy as np
import pytest

import hlevo

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENTS = {name: ROOT / "experiments" / f"{name}.yaml"
               for name in ("geneva_zurich", "route_500km", "route_1000km")}


@pytest.fixture(scope="session")
def gz():
    """The Geneva-Zurich experiment."""
    return hlevo.load_experiment(EXPERIMENTS["geneva_zurich"])


@pytest.fixture(scope="session")
def experiments():
    return {name: hlevo.load_experiment(path) for name, path in EXPERIMENTS.items()}



def constant_profiles(exp):
    """Constant-per-zone profiles of a 3-zone route: a 12 x 8 x 3 grid inside the paper's
    bounds (20), one row of per-step accelerations each."""
    from hlevo.profile import constant_per_zone

    levels = [(a1, a2, a3) for a1 in np.linspace(0.05, 0.9, 12)
              for a2 in np.linspace(0.05, 0.6, 8) for a3 in np.linspace(0, 0.001, 3)]
    return np.array([constant_per_zone(exp.route, lv) for lv in levels])
