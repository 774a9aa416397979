"""Replays: a walk's standalone Meshcat recording, an HTML page that plays it in a browser with no
server (three.js and the animation inlined, `Meshcat.StaticHtml`).

A walk is recorded when its diagram has a Meshcat (`simulate_walking(meshcat=...)`): the robot's
poses (MeshcatVisualizer) and the foot contact forces (`sim.diagram.add_contact_forces`), at
their publish periods. Without a Meshcat the diagram has neither System.
"""

from __future__ import annotations

import logging

import numpy as np

CAMERA_HEIGHT_M = 0.3  # m: the camera above the floor
CAMERA_MIN_DISTANCE_M = 0.6  # m: the camera at least this far from the middle of the walk


def recorder():
    """A Meshcat to record walks on: pydrake's server on localhost (the first free port from 7000),
    with no browser needed, started without its "listening" message; `recording_html` after each
    walk."""
    from pydrake.geometry import Meshcat

    logger = logging.getLogger("drake")  # pydrake's import set it to INFO
    level = logger.level
    logger.setLevel(max(level, logging.WARNING))
    try:
        return Meshcat()
    finally:
        logger.setLevel(level)


def clear(meshcat) -> None:
    """Empty the scene and the recording, for the next walk on the same Meshcat."""
    meshcat.Delete()
    meshcat.DeleteRecording()


def aim_camera(meshcat, path_xyz) -> None:
    """The camera at CAMERA_HEIGHT_M, in front of and to the right of the walk, looking at the middle
    of `path_xyz` ((N, 3) m, e.g. the pelvis along the walk; world x sideways, y forward, z up),
    far enough that the whole path is in view: at least CAMERA_MIN_DISTANCE_M, or the path's
    length from its middle."""
    path = np.asarray(path_xyz, float).reshape(-1, 3)
    lo, hi = path.min(axis=0), path.max(axis=0)
    middle = 0.5 * (lo + hi)
    reach = max(CAMERA_MIN_DISTANCE_M, float(np.linalg.norm(hi[:2] - lo[:2])))
    target = np.array([middle[0], middle[1], 0.5 * middle[2]])
    camera = np.array([middle[0] + 0.8 * reach, middle[1] - 0.6 * reach, CAMERA_HEIGHT_M])
    meshcat.SetCameraPose(camera, target)


def recording_html(meshcat, path_xyz) -> str:
    """The standalone page of the walk recorded on `meshcat` (its scene and published recording),
    the camera aimed along `path_xyz` (`aim_camera`)."""
    aim_camera(meshcat, path_xyz)
    return meshcat.StaticHtml()
