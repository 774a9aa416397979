"""The step problem's layout: where each block of the parameter vector lives, the phases' arrays, the SSP's time grid
(its knots at fixed fractions of the SSP within a bucket of durations: `ssp_fractions`)."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from biped_drake.model.arrays import is_jax


class Layout:
    """Where each block lives in a parameter vector."""

    ssp = slice(0, 12)
    dsp1 = slice(12, 24)
    t4_state = slice(24, 30)  # left hip, knee, ankle at t4 and their rates
    dsp2 = slice(30, 42)
    k = slice(42, 45)

    def __init__(
        self,
        free_rest: bool,
        free_k_prime: bool = False,
        free_activation: bool = False,
        dsp_ankle: bool = False,
        powered_swing: bool = False,
    ):
        self.rest = slice(45, 48) if free_rest else None
        end = 48 if free_rest else 45
        self.k_prime = slice(end, end + 3) if free_k_prime else None  # appended springs' k' (composite)
        end += 3 if free_k_prime else 0
        self.activation = slice(end, end + 3) if free_activation else None  # their activation angles
        end += 3 if free_activation else 0
        # the passive ankle's motor torque in DSP1 and DSP2 (N*m), ANKLE_TORQUE_TERMS each
        self.dsp1_ankle = slice(end, end + ANKLE_TORQUE_TERMS) if dsp_ankle else None
        self.dsp2_ankle = slice(end + ANKLE_TORQUE_TERMS, end + 2 * ANKLE_TORQUE_TERMS) if dsp_ankle else None
        end += 2 * ANKLE_TORQUE_TERMS if dsp_ankle else 0
        # the swing hip and knee's SSP polynomial coefficients, 4 each (`optimization.swing: powered`)
        self.swing = slice(end, end + 8) if powered_swing else None
        self.size = end + 8 if powered_swing else end

    def columns(self, block: slice | None) -> np.ndarray:
        """The parameter indices of `block` (none when the block is absent)."""
        return np.arange(self.size)[block] if block is not None else np.zeros(0, int)

    def spring_columns(self) -> np.ndarray:
        """Columns of the spring numbers (K, and rest angles, k' and activation angles when free)."""
        return np.concatenate([self.columns(b) for b in (self.k, self.rest, self.k_prime, self.activation)])


ANKLE_TORQUE_TERMS = 6


@dc.dataclass
class PhaseArrays:
    """One phase on its grid, batched: time (n,), q, v, a (B, n, 9), wrenches (B, n, 3), tau (B, n, 6)."""

    name: str
    time: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    f_left: np.ndarray
    f_right: np.ndarray
    tau: np.ndarray
    powered: np.ndarray  # (6,) bool
    reach: np.ndarray | None = None  # DSP: passive leg stretch / full length
    spring_tau: np.ndarray | None = None  # (B, n, 6) N*m, the springs' torque K (theta - rest)


def ssp_grid(duration: float, h_max: float, h0: float = 5e-4, growth: float = 1.15) -> np.ndarray:
    """SSP instants: steps from h0 growing by `growth` up to h_max, then h_max (s).

    Lift-off starts a fast transient (the swing leg's damping against its inertia, time
    constants down to 0.5 ms); the fine start resolves it, the rest needs no such steps."""
    steps, h = [], h0
    while sum(steps) + h < duration and h < h_max:
        steps.append(h)
        h *= growth
    rest = duration - sum(steps)
    n = max(1, int(math.ceil(rest / h_max - 1e-9)))
    steps.extend([rest / n] * n)
    return np.concatenate([[0.0], np.cumsum(steps)])


SSP_BUCKET_BASE_S = 0.5  # s, the smallest SSP bucket at or above 0.5 s is the paper's SSP itself


def ssp_bucket(duration: float) -> float:
    """The SSP's bucket duration D (s): the smallest 0.5 s x 2^k (k any integer) at or above
    `duration`. Every SSP in (D/2, D] shares the knot count of `ssp_grid(D, h)` (its fractions,
    `ssp_fractions`), so one compiled program serves it; D = duration on the paper's 0.5 s (and on
    1 s, 2 s, ...), whose grid is `ssp_grid(duration, h)` itself."""
    if not duration > 0:
        raise ValueError(f"an SSP of {duration} s")
    D = SSP_BUCKET_BASE_S
    while D < duration:
        D *= 2.0
    while D / 2.0 >= duration:
        D /= 2.0
    return D


def ssp_fractions(duration: float, h_max: float) -> np.ndarray:
    """The SSP's knots as fractions of its duration (n + 1,), from 0 to 1: those of
    `ssp_grid(D, h_max)` for the bucket D of `duration` (`ssp_bucket`). Scaled by the duration
    (s), its steps are (duration / D) <= 1 times the bucket's: the lift-off start from
    h0 (duration / D), never longer than h_max; dividing and scaling by D, a power of two
    times 0.5 s, is exact, so an SSP of D seconds has exactly `ssp_grid(D, h_max)`'s instants."""
    D = ssp_bucket(duration)
    return ssp_grid(D, h_max) / D


def distinct_rows(X, cols):
    """(first, inverse): rows of X that differ in `cols`, and each row's index among them
    (a phase that depends only on `cols` is computed once per distinct row; every row of a
    JAX array, whose values are not known while it is traced)."""
    if is_jax(X):
        return np.arange(X.shape[0]), np.arange(X.shape[0])
    _, first, inverse = np.unique(X[:, cols], axis=0, return_index=True, return_inverse=True)
    return first, inverse.ravel()
