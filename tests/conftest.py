"""Shared fixtures and helpers of the tests: the shipped experiments, a small explorer search
and a tiny explorer run with its report, constant-per-zone profiles."""

import dataclasses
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


def small(exp, population=24, generations=8, seed=3, **search):
    """``exp`` with a small search budget: the edge stage's solves too (2 iterations, 100
    sampled designs a pack)."""
    search.setdefault("edge_iterations", 2)
    search.setdefault("edge_samples", 100)
    return dataclasses.replace(exp, search=dataclasses.replace(
        exp.search, population_size=population, generations=generations, seed=seed, **search))


@pytest.fixture(scope="session")
def tiny(gz, tmp_path_factory):
    """A tiny explorer run of Geneva-Zurich with its report."""
    from hlevo.review.report import write_report
    from hlevo.runs.explorer import run_explorer

    path = tmp_path_factory.mktemp("report") / "run"
    run_explorer(small(gz, population=40, generations=10), path)
    write_report(path)
    return hlevo.load_run(path)


def constant_profiles(exp):
    """Constant-per-zone profiles of a 3-zone route: a 12 x 8 x 3 grid inside the paper's
    bounds (20), one row of per-step accelerations each."""
    from hlevo.model.spaces import constant_per_zone

    levels = [(a1, a2, a3) for a1 in np.linspace(0.05, 0.9, 12)
              for a2 in np.linspace(0.05, 0.6, 8) for a3 in np.linspace(0, 0.001, 3)]
    return np.array([constant_per_zone(exp.route, lv) for lv in levels])


def short_route():
    """A 30 km route in the paper's zone pattern (300 steps: an NLP solve takes about a
    second), T_max 4 min."""
    return hlevo.problem.parts.Route.from_dict(dict(
        name="short", length_km=30, dx_m=100.0, v_max_km_h=1200.0, t_max_min=4.0,
        tube_air_density_kg_m3=0.0594, gravity_m_s2=9.81,
        zones=[{"name": "M1", "end_km": 2, "a_min_g": 0.05, "a_max_g": 0.9},
               {"name": "M2", "end_km": 6, "a_min_g": 0.05, "a_max_g": 0.6},
               {"name": "M3", "end_km": 26, "a_min_g": 0.0, "a_max_g": 0.001},
               {"name": "M4", "end_km": 30, "braking": True}]))
