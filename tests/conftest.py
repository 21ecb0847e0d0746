from pathlib import Path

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

