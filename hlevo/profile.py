"""Acceleration profiles: from a few numbers per zone to one acceleration per propelled step."""

from __future__ import annotations

import numpy as np

from .config import Route

__all__ = ["constant_per_zone"]


def constant_per_zone(route: Route, accel_g) -> np.ndarray:
    """One constant acceleration per propelled zone [g] -> per-step accelerations [m/s^2]."""
    accel_g = np.asarray(accel_g, dtype=float)
    names = [z.name for z in route.propelled_zones]
    if accel_g.shape != (len(names),):
        raise ValueError(f"expected one acceleration per propelled zone ({', '.join(names)}), "
                         f"got {accel_g.size}")
    return np.repeat(accel_g * route.gravity_m_s2, route.zone_steps)
