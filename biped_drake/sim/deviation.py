"""How the simulated robot differs from the one the gait was designed on (model error): the plant
gets the deviation, the controller keeps the design's model. The URDF stays the nominal robot:
masses and centres of mass are set in the plant's context after parsing."""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from biped_drake.config import LEG_JOINTS, LEGS, BipedConfig
from biped_drake.model.springs import SpringSet

BODIES = ("pelvis", *(f"{leg}_{part}" for leg in LEGS for part in ("thigh", "shank", "foot")))


@dc.dataclass
class RobotDeviation:
    """The true robot: `config` for its physics (damping, gear friction, motor, foot and floor;
    the controller keeps the design config), each body's mass times `mass_scale[body]` and its
    COM moved by `com_shift_m[body]` (m, body frame), each spring's stiffness times
    `spring_scale[joint kind]`, and `joint_error_rad` added to the actuated joints' start."""

    config: BipedConfig
    mass_scale: dict = dc.field(default_factory=dict)
    com_shift_m: dict = dc.field(default_factory=dict)
    spring_scale: dict = dc.field(default_factory=dict)
    joint_error_rad: np.ndarray | None = None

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
    config: BipedConfig, fraction: float, rng: np.random.Generator, *, num_joints: int
) -> RobotDeviation:
    """Every model quantity drawn within +-`fraction` of its design value, uniformly: the link
    masses, the COMs (by fraction x 1 cm), the springs, the mechanical and back-EMF damping (the
    winding resistance), the gear friction, the foot's friction coefficient and the floor's
    stiffness; and a start error of the actuated joints of up to fraction x 0.1 rad."""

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
    )
