"""Choosing designs (hlevo.search.dominance): the feasible non-dominated distinct front, O1/O2
minimisers, pymoo's knee and pseudo-weights."""

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hlevo.search.dominance import front_indices, pick_designs


def synthetic_front(cells, accel, o1, o2, feasible=None):
    n = len(cells)
    return pd.DataFrame({"f:n_cells": cells, "f:-accel_norm": -np.asarray(accel, float),
                         "n_cells": cells, "O1_MW_per_min": o1, "O2_Wh_per_km_pax_min": o2,
                         "feasible": np.ones(n, bool) if feasible is None else feasible})


def by_name(picks):
    return {p.name: p for p in picks}


def test_o1_o2_minimisers_and_ties_to_the_smaller_pack():
    front = synthetic_front([100, 200, 300, 400], [1, 2, 3, 4], [0.5, 0.2, 0.2, 0.9],
                            [1.0, 0.8, 0.3, 0.3])
    picks = by_name(pick_designs(front))
    assert picks["O1"].row == 1  # tie 0.2 at rows 1 and 2: the smaller pack
    assert picks["O2"].row == 2
    assert picks["smallest"].row == 0 and picks["max accel_norm"].row == 3


def test_infeasible_designs_are_never_picked():
    front = synthetic_front([100, 200, 300], [1, 2, 3], [0.1, 0.2, 0.3], [0.1, 0.2, 0.3],
                            feasible=[False, True, True])
    picks = by_name(pick_designs(front))
    assert picks["O1"].row == 1 and picks["smallest"].row == 1
    with pytest.raises(ValueError, match="no feasible design"):
        pick_designs(front.iloc[:1])
    with pytest.raises(ValueError, match="one non-negative weight per objective"):
        pick_designs(front, weights=[1.0])


def test_knee_and_pseudo_weights_on_an_l_shaped_front():
    cells = np.linspace(1000, 20000, 20)
    accel = np.where(cells <= 5000, 10 + 30 * (cells - 1000) / 4000, 40 + (cells - 5000) / 1500)
    front = synthetic_front(cells, accel, cells / 1e4, cells / 1e4)
    picks = by_name(pick_designs(front))
    assert front.n_cells[picks["knee"].row] == 5000  # the corner
    weighted = by_name(pick_designs(front, weights=[0.0, 1.0]))["weights"].row
    assert front.n_cells[weighted] == 20000  # all weight on ||a||_2: the far end


def test_front_indices_keeps_feasible_nondominated_distinct():
    F = np.array([[1, 5], [2, 3], [2, 3], [3, 4], [0, 9], [4, 1]], float)
    G = np.array([[0], [0], [0], [0], [0.1], [0]], float)
    np.testing.assert_array_equal(front_indices(F, G), [0, 1, 5])


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 40), st.integers(1, 3))
def test_front_indices_is_the_definition(seed, n, m):
    """Against the definition, on few distinct values (many equal rows): the rows that are
    feasible, not dominated by a feasible row, and the first of their equal rows."""
    rng = np.random.default_rng(seed)
    F = rng.integers(0, 4, (n, m)).astype(float)
    G = rng.integers(-1, 2, (n, 2)).astype(float)
    ok = np.all(G <= 0, axis=1)
    expected = [i for i in range(n) if ok[i]
                and not any(ok[j] and np.all(F[j] <= F[i]) and np.any(F[j] < F[i])
                            for j in range(n))
                and not any(ok[j] and np.array_equal(F[j], F[i]) for j in range(i))]
    np.testing.assert_array_equal(front_indices(F, G), expected)
