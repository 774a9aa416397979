"""How the simulated robot differs from the one the gait was designed on (model error): the plant
gets the deviation, the controller keeps the design's model. The URDF stays the nominal robot:
masses and centres of mass are set in the plant's context after parsing."""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from biped_drake.config import LEG_JOINTS, LEGS, BipedConfig
from biped_drake.model.springs import SpringSet

BODIES = ("pelvis", *(f"{leg}_{part}" for leg in LEGS for part in ("thigh", "shank", "foot")))
# the Monte Carlo's sensor noise (standard deviations): the AX-12A reads its angle in steps of
# 0.29 deg (0.0051 rad), a quantization noise of 0.0051 / sqrt(12) = 0.0015 rad; its rate
# reading is filtered, assumed 0.05 rad/s
ANGLE_NOISE_RAD = 0.0015
RATE_NOISE_RAD_PER_S = 0.05


@dc.dataclass
class RobotDeviation:
    """The true robot: `config` for its physics (damping, gear friction, motor, foot and floor;
    the controller keeps the design config), each body's mass times `mass_scale[body]` and its
    COM moved by `com_shift_m[body]` (m, body frame), each spring's stiffness times
    `spring_scale[joint kind]`, and `joint_error_rad` added to the actuated joints' start; and
    sensor noise: white Gaussian noise of `angle_noise_rad` and `rate_noise_rad_per_s` (standard
    deviations) on the actuated joints' measured angles and rates, drawn anew every plant step
    from numpy's generator seeded `noise_seed`."""

    config: BipedConfig
    mass_scale: dict = dc.field(default_factory=dict)
    com_shift_m: dict = dc.field(default_factory=dict)
    spring_scale: dict = dc.field(default_factory=dict)
    joint_error_rad: np.ndarray | None = None
    angle_noise_rad: float = 0.0
    rate_noise_rad_per_s: float = 0.0
    noise_seed: tuple = (0,)

    def sensor_noise(self, handles, *, duration_s: float, time_step_s: float):
        """The noise added to the measured plant state (nx) at every plant step, a zero-order hold
        (`schedule.held_at_steps`); None without noise."""
        if not (self.angle_noise_rad > 0 or self.rate_noise_rad_per_s > 0):
            return None
        from biped_drake.sim.schedule import held_at_steps

        plant = handles.plant
        nq = plant.num_positions()
        count = round(duration_s / time_step_s) + 2
        rng = np.random.default_rng(list(self.noise_seed))
        rows = np.zeros((count, nq + plant.num_velocities()))
        n = len(handles.joint_names)
        rows[:, handles.actuated_position_indices()] = rng.normal(0.0, self.angle_noise_rad, (count, n))
        rows[:, nq + handles.actuated_velocity_indices()] = rng.normal(0.0, self.rate_noise_rad_per_s, (count, n))
        return held_at_steps(rows, time_step_s)

    def springs(self, springs: SpringSet | None) -> SpringSet | None:
        if springs is None or not self.spring_scale:
            return springs
        stiffness = {j: k * self.spring_scale.get(j, 1.0) for j, k in springs.stiffness.items()}
        return dc.replace(springs, stiffness=stiffness)

    def apply(self, plant, model, context) -> None:
        """Masses and COMs into the plant's context (its parameters)."""
        for name, scale in self.mass_scale.items():
            body = plant.GetBodyByName(name, model)
            body.SetMass(context, body.default_mass() * scale)
        for name, shift in self.com_shift_m.items():
            body = plant.GetBodyByName(name, model)
            body.SetCenterOfMassInBodyFrame(context, body.default_com() + np.asarray(shift, float))


def sample_deviation(
    config: BipedConfig, fraction: float, rng: np.random.Generator, *, num_joints: int, sensor_noise: bool = True
) -> RobotDeviation:
    """Every model quantity drawn within +-`fraction` of its design value, uniformly: the link
    masses, the COMs (by fraction x 1 cm), the springs, the mechanical and back-EMF damping (the
    winding resistance), the gear friction, the foot's friction coefficient and the floor's
    stiffness; a start error of the actuated joints of up to fraction x 0.1 rad; and, with
    `sensor_noise`, the encoders' noise (`ANGLE_NOISE_RAD`, `RATE_NOISE_RAD_PER_S`), seeded from `rng`."""

    def draw():
        return float(1.0 + rng.uniform(-fraction, fraction))

    r, m, f = config.robot, config.motor, config.foot
    true = dc.replace(
        config,
        robot=dc.replace(
            r,
            joint_damping_Nms_per_rad=r.joint_damping_Nms_per_rad * draw(),
            gear_coulomb_friction_Nm=r.gear_coulomb_friction_Nm * draw(),
        ),
        motor=dc.replace(m, winding_resistance_ohm=m.winding_resistance_ohm * draw()),
        foot=dc.replace(
            f,
            mu_static=f.mu_static * draw(),
            point_contact_stiffness_N_per_m=f.point_contact_stiffness_N_per_m * draw(),
        ),
    )
    return RobotDeviation(
        config=true,
        mass_scale={b: draw() for b in BODIES},
        com_shift_m={b: rng.uniform(-fraction, fraction, 3) * 0.01 for b in BODIES},
        spring_scale={j: draw() for j in LEG_JOINTS},
        joint_error_rad=rng.uniform(-fraction, fraction, num_joints) * 0.1,
        angle_noise_rad=ANGLE_NOISE_RAD if sensor_noise else 0.0,
        rate_noise_rad_per_s=RATE_NOISE_RAD_PER_S if sensor_noise else 0.0,
        noise_seed=(int(rng.integers(2**32)),),
    )
