"""Row screening (`optimization.row_screening: slack`): the constraint rows that can bind near a
point, the others left out of the solve and checked at its answer."""

from __future__ import annotations

import numpy as np

SCREENING_ROUNDS = 4  # re-solves with the violated rows added, before one on every row
SCREENING_TOLERANCE = 1e-7  # a dropped row this far past its bound joins the problem (its unit)
SCREENING_NEIGHBOURS = 4  # grid instants either side of a kept row, kept too (the binding set moves)
# slack (g - lower bound) below which an inequality row is kept, by constraint kind, in its unit
SCREENING_SLACK = {
    "torque limit": 0.9,  # N*m
    "normal force": 3.0,  # N
    "friction": 3.0,  # N
    "centre of pressure": 0.15,  # N*m
    "ZMP in the support polygon": 0.15,  # N*m
    "passive leg reach": 0.03,  # of the leg's length
    "swing foot clearance": 0.01,  # m
}


def screened_rows(g, lo, hi, names) -> np.ndarray:
    """The rows that can bind near g: every equality, and every inequality within its kind's
    SCREENING_SLACK of its bound, with SCREENING_NEIGHBOURS instants either side."""
    limit = np.array([next((v for k, v in SCREENING_SLACK.items() if n.endswith(k)), np.inf) for n in names])
    slack = np.minimum(g - lo, hi - g)
    near = (lo == hi) | (slack < limit)
    return with_neighbours(near, names)


def with_neighbours(mask, names) -> np.ndarray:
    """mask widened by SCREENING_NEIGHBOURS rows either side within rows of the same name."""
    out = mask.copy()
    same = np.array(names, dtype=object)
    for shift in range(1, SCREENING_NEIGHBOURS + 1):
        out[:-shift] |= mask[shift:] & (same[:-shift] == same[shift:])
        out[shift:] |= mask[:-shift] & (same[shift:] == same[:-shift])
    return out
