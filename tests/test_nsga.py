"""hlevo.nsga: NSGA-II on arrays is NSGA-II: on pymoo's test problems it reaches the fronts
pymoo's own NSGA2 reaches with the same budget, and its steps keep NSGA-II's rules."""

import pickle

import numpy as np
import pytest
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.repair import NoRepair, Repair
from pymoo.indicators.igd import IGD
from pymoo.operators.sampling.rnd import FloatRandomSampling
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from hlevo.nsga import ArrayNSGA2, violation


def zdt(problem, X):
    return problem.evaluate(X, return_as_dictionary=True)["F"]


def run(problem, pop_size, n_gen, seed):
    algorithm = ArrayNSGA2(problem, pop_size, n_gen, seed, FloatRandomSampling(), NoRepair())
    while algorithm.has_next():
        X = algorithm.ask()
        out = problem.evaluate(X, return_as_dictionary=True)
        algorithm.tell(X, out["F"], out.get("G", np.zeros((len(X), 0))))
    return algorithm


@pytest.mark.parametrize("name", ["zdt1", "zdt3", "bnh", "srn"])
def test_reaches_the_front_pymoos_nsga2_reaches(name):
    """IGD to the true front after the same budget, over three seeds each: the median within
    1.5x of pymoo's NSGA2, and below 1 % of the front's extent. bnh and srn have two inequality constraints each."""
    problem = get_problem(name)
    front = problem.pareto_front()
    igd = IGD(front)
    ours, pymoos = [], []
    for seed in (1, 2, 3):
        a = run(problem, 100, 150, seed)
        feasible = violation(a.G) <= 0
        ours.append(igd(a.F[feasible]))
        res = minimize(problem, NSGA2(pop_size=100), ("n_gen", 150), seed=seed)
        pymoos.append(igd(res.F))
    assert np.median(ours) <= 1.5 * np.median(pymoos) + 1e-4, (ours, pymoos)
    assert np.median(ours) < 0.01 * np.ptp(front, axis=0).max()  # 1 % of its extent


def test_offspring_are_new_and_repaired_and_the_population_keeps_its_size():
    problem = get_problem("zdt1")

    class Grid(Repair):  # a repair that makes duplicates likely
        def _do(self, problem, X, **kwargs):
            return np.round(X, 1)

    a = ArrayNSGA2(problem, 50, 5, 7, FloatRandomSampling(), Grid())
    seen = set()
    while a.has_next():
        X = a.ask()
        assert np.array_equal(X, np.round(X, 1))
        rows = {x.tobytes() for x in X}
        assert len(rows) == len(X)  # no copies within a generation
        assert not rows & {x.tobytes() for x in a.X}  # nor of the population
        seen |= rows
        a.tell(X, zdt(problem, X), np.zeros((len(X), 0)))
        assert len(a.X) == 50
    assert len(seen) > 100


def test_survival_is_feasibility_first_then_rank():
    problem = get_problem("zdt1")
    a = ArrayNSGA2(problem, 4, 2, 1, FloatRandomSampling(), NoRepair())
    F = np.array([[0.0, 1.0], [1.0, 0.0], [0.5, 0.5], [0.9, 0.9], [0.0, 0.0], [2.0, 2.0]])
    G = np.array([[0.0], [0.0], [0.0], [0.0], [3.0], [1.0]])  # the best F is infeasible
    keep, rank, crowding = a._survive(F, G, 4)
    assert list(keep) == [0, 1, 2, 3]
    assert list(rank) == [0, 0, 0, 1]
    keep, rank, _ = a._survive(F, G, 5)
    assert list(keep[4:]) == [5] and np.isnan(rank[4])  # the least violation next


def test_tournaments_prefer_feasible_then_rank_then_crowding():
    problem = get_problem("zdt1")
    a = ArrayNSGA2(problem, 4, 2, 1, FloatRandomSampling(), NoRepair())
    a.X = np.eye(4, problem.n_var)
    a.G = np.array([[0.0], [0.0], [0.0], [2.0]])
    a.rank = np.array([0.0, 0.0, 1.0, np.nan])
    a.crowding = np.array([np.inf, 0.5, np.inf, np.nan])
    wins = np.bincount(a._tournaments(2000).ravel(), minlength=4)
    # design 0 beats every other one; 3 (infeasible) loses to all; 1 beats 2 on rank
    assert wins[0] > wins[1] > wins[2] > wins[3] == 0


def test_a_pickled_run_goes_on_to_the_same_result():
    problem = get_problem("zdt1")
    a = run(problem, 40, 12, 5)
    b = ArrayNSGA2(problem, 40, 12, 5, FloatRandomSampling(), NoRepair())
    for _ in range(6):
        X = b.ask()
        b.tell(X, zdt(problem, X), np.zeros((len(X), 0)))
    b = pickle.loads(pickle.dumps(b))
    while b.has_next():
        X = b.ask()
        b.tell(X, zdt(problem, X), np.zeros((len(X), 0)))
    np.testing.assert_array_equal(a.X, b.X)
