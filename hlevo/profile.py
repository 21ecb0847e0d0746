"""Acceleration profiles: from a few numbers per zone to one acceleration per propelled step.

The explorer's design vector is, per propelled zone, the coefficients of a clamped B-spline
along the zone, each in [0, 1], then the integer cells in parallel Np::

    x = [c_M1_0 .. c_M1_K1-1, c_M2_0 .., ..., Np]
    a_j = a_min,z + s_z(t_j) (a_max,z - a_min,z),   s_z(t) = sum_k c_k B_k(t)

B-spline basis functions are non-negative and sum to one, so ``s_z`` lies in [0, 1] and
every acceleration inside its zone's bounds by construction (the convex-hull property).
The map is linear in the coefficients: one matrix product per zone for a population.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.interpolate import BSpline

from .config import Experiment, Route

__all__ = ["DesignSpace", "bspline_basis", "constant_per_zone"]


def constant_per_zone(route: Route, accel_g) -> np.ndarray:
    """One constant acceleration per propelled zone [g] -> per-step accelerations [m/s^2]."""
    accel_g = np.asarray(accel_g, dtype=float)
    names = [z.name for z in route.propelled_zones]
    if accel_g.shape != (len(names),):
        raise ValueError(f"expected one acceleration per propelled zone ({', '.join(names)}), "
                         f"got {accel_g.size}")
    return np.repeat(accel_g * route.gravity_m_s2, route.zone_steps)


def bspline_basis(n_knots: int, n_steps: int) -> np.ndarray:
    """(n_steps, n_knots) clamped uniform B-spline basis at the zone's step midpoints.

    Degree ``min(3, n_knots - 1)``: one knot is a constant, two a straight line, four or more
    a cubic spline. Rows are non-negative and sum to one.
    """
    degree = min(3, n_knots - 1)
    inner = np.linspace(0.0, 1.0, n_knots - degree + 1)
    knots = np.concatenate([np.zeros(degree), inner, np.ones(degree)])
    t = (np.arange(n_steps) + 0.5) / n_steps
    return BSpline.design_matrix(t, knots, degree).toarray()


@dataclass(frozen=True)
class DesignSpace:
    """The explorer's design vector for an experiment: spline coefficients, then Np."""

    experiment: Experiment

    @property
    def knots(self) -> dict[str, int]:
        """Spline coefficients per propelled zone (``search.knots``; 4 where not given)."""
        given = self.experiment.search.knots
        return {z.name: given.get(z.name, 4) for z in self.experiment.route.propelled_zones}

    @property
    def names(self) -> list[str]:
        """Names of the decision variables: ``M1_c0 ... n_parallel``."""
        return [f"{zone}_c{k}" for zone, n in self.knots.items() for k in range(n)] + ["n_parallel"]

    @property
    def n_var(self) -> int:
        return len(self.names)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the design vector."""
        pack, n = self.experiment.pack, self.n_var - 1
        return (np.append(np.zeros(n), pack.n_parallel_min).astype(float),
                np.append(np.ones(n), pack.n_parallel_max).astype(float))

    @cached_property
    def bases(self) -> list[np.ndarray]:
        """Per propelled zone, its (steps, coefficients) B-spline basis."""
        steps = self.experiment.route.zone_steps
        return [bspline_basis(k, n) for k, n in zip(self.knots.values(), steps)]

    def accel(self, X) -> np.ndarray:
        """Design vectors (designs, n_var) -> accelerations (designs, propelled steps) [m/s^2]."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.n_var:
            raise ValueError(f"expected design vectors of {self.n_var} values "
                             f"({', '.join(self.names)}), got {X.shape[1]}")
        route = self.experiment.route
        g, parts, start = route.gravity_m_s2, [], 0
        for zone, basis in zip(route.propelled_zones, self.bases):
            coef = np.clip(X[:, start:start + basis.shape[1]], 0.0, 1.0)
            lo, hi = zone.a_min_g * g, zone.a_max_g * g
            # a fixed order of elementwise products and sums (not BLAS or einsum, whose order
            # depends on batch size and memory layout): each design's profile is bitwise the
            # same however it is decoded
            shape = coef[:, :1] * basis[:, 0]
            for k in range(1, basis.shape[1]):
                shape = shape + coef[:, k:k + 1] * basis[:, k]
            parts.append(np.clip(lo + shape * (hi - lo), lo, hi))  # clip: rounding only
            start += basis.shape[1]
        return np.hstack(parts)

    def n_parallel(self, X) -> np.ndarray:
        """Whole cells in parallel of each design vector (its last entry)."""
        np_col = np.atleast_2d(np.asarray(X, dtype=float))[:, -1]
        if not np.all(np_col == np.round(np_col)):
            raise ValueError("the n_parallel entry of a design vector must be a whole number")
        return np_col.astype(np.int64)
