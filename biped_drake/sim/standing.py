"""Standing under PD + static feedforward in posture 1 (both feet flat, l_step / 2 apart)."""

from __future__ import annotations

import dataclasses as dc
import time

import numpy as np

from biped_drake.config import LEGS, BipedConfig
from biped_drake.model.postures import posture_to_q, solve_postures
from biped_drake.model.spring_sizing import resolve_spring_set
from biped_drake.model.statics import static_feedforward
from biped_drake.sim.control import ConstantReference
from biped_drake.sim.diagram import build_biped_diagram, make_simulator
from biped_drake.sim.logs import track_bodies


@dc.dataclass
class StandingResult:
    metrics: dict
    times: np.ndarray
    pelvis_xyz: np.ndarray  # m, per logged sample
    feet_xyz: dict  # leg -> (N, 3) m


def run_standing(
    config: BipedConfig, *, dim: str = "3d", springs: str | None = None, duration_s: float = 3.0, meshcat=None
) -> StandingResult:
    """Simulate standing for duration_s; metrics: fell, drift, slip, real-time factor."""
    springs = springs or config.springs.mode
    postures = solve_postures(config)
    spring_set = resolve_spring_set(config, postures, mode=springs) if springs != "none" else None

    def make_reference(handles):
        q0 = posture_to_q(handles, postures.by_index[1])
        u, _, _ = static_feedforward(handles, q0, springs=spring_set)
        return ConstantReference(q0[handles.actuated_position_indices()], u)

    bd = build_biped_diagram(
        config,
        dim=dim,
        springs=springs,
        mode="powered",
        make_reference=make_reference,
        num_steps=0,
        spring_set=spring_set,
        meshcat=meshcat,
    )
    q0 = posture_to_q(bd.handles, postures.by_index[1])
    simulator = make_simulator(bd, q0, config=config)
    if meshcat is not None:
        bd.meshcat_visualizer.StartRecording()
    start = time.perf_counter()
    simulator.AdvanceTo(duration_s)
    wall = time.perf_counter() - start
    if meshcat is not None:
        bd.meshcat_visualizer.PublishRecording()
    log = bd.state_logger.FindLog(simulator.get_context())
    times, states = log.sample_times(), log.data()
    tracks = track_bodies(bd.handles, times, states, ["pelvis", "left_foot", "right_foot"])
    pelvis = tracks["pelvis"]
    feet = {leg: tracks[f"{leg}_foot"] for leg in LEGS}
    drift = float(np.max(np.linalg.norm(pelvis - pelvis[0], axis=1)))
    slip = max(float(np.max(np.linalg.norm(f[:, :2] - f[0, :2], axis=1))) for f in feet.values())
    fell = bool(np.min(pelvis[:, 2]) < config.simulation.fall_pelvis_height_m)
    metrics = {
        "command": "stand",
        "dim": dim,
        "springs": springs,
        "duration_s": duration_s,
        "fell": fell,
        "max_pelvis_drift_m": drift,
        "max_foot_slip_m": slip,
        "min_pelvis_height_m": float(np.min(pelvis[:, 2])),
        "max_abs_actuation_Nm": float(np.max(np.abs(bd.actuation_logger.FindLog(simulator.get_context()).data()))),
        "real_time_factor": duration_s / wall,
        "wall_time_s": wall,
        "time_step_s": config.simulation.time_step_s,
    }
    return StandingResult(metrics, times, pelvis, feet)
