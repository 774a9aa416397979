"""The support region of the feet: the sagittal support interval and the 2D polygon of the soles in
contact, and a point's margin inside it (m). Used by the evaluators and the walking metrics."""

from __future__ import annotations

import math

import numpy as np


def support_interval(foot_y, in_contact, half_length):
    """Sagittal support polygon [lo, hi] (m) of the feet in contact; NaN when none."""
    ys = [(y - half_length, y + half_length) for y, c in zip(foot_y, in_contact) if c]
    if not ys:
        return math.nan, math.nan
    return min(a for a, _ in ys), max(b for _, b in ys)


def support_polygon(centers, in_contact, half_length, half_width, yaws=None) -> np.ndarray:
    """Convex hull (counter-clockwise vertices (k, 2), m) of the soles in contact, each a rectangle
    half_width across (x) and half_length along (y) about its centre (x, y), turned by its yaw
    (rad, default 0); empty when none."""
    yaws = np.zeros(len(centers)) if yaws is None else yaws
    corners = []
    for c, on, psi in zip(centers, in_contact, yaws):
        if not on:
            continue
        R = np.array([[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]])
        corners += [
            np.asarray(c, float) + R @ np.array([sx * half_width, sy * half_length]) for sx in (-1, 1) for sy in (-1, 1)
        ]
    if not corners:
        return np.zeros((0, 2))
    from scipy.spatial import ConvexHull

    pts = np.array(corners)
    return pts[ConvexHull(pts).vertices]  # scipy gives 2D hulls counter-clockwise


def polygon_margin(point, vertices) -> float:
    """Signed distance (m) from point to the convex polygon's edges, positive inside: the
    smallest distance to an edge's line inside; outside, minus the distance to the nearest edge
    line it lies beyond (exact except beyond a corner, where it is a lower bound)."""
    v = np.asarray(vertices, float)
    if len(v) < 3 or np.any(np.isnan(point)):
        return math.nan
    edges = np.roll(v, -1, axis=0) - v
    inward = np.stack([-edges[:, 1], edges[:, 0]], axis=1) / np.linalg.norm(edges, axis=1)[:, None]
    return float(np.min(np.einsum("ij,ij->i", inward, np.asarray(point, float) - v)))
