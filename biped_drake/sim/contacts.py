"""Per-foot contact force and centre of pressure from the plant's contact results."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, LeafSystem

from biped_drake.config import LEGS


class FootContacts(LeafSystem):
    """Contact results -> per foot [f_x, f_y, f_z (N, on the foot, world), CoP x, y (m), points]
    for left then right, and a last entry: the number of contacts on any other body; and
    `time_without_contact` (2, s) since each foot last touched the floor."""

    def __init__(self, plant, model, period_s: float = 1e-3):
        super().__init__()
        self._feet = {plant.GetBodyByName(f"{leg}_foot", model).index(): i for i, leg in enumerate(LEGS)}
        self.DeclareAbstractInputPort("contact_results", plant.get_contact_results_output_port().Allocate())
        # computed from the contact results only (not this System's state), so the logger and the
        # fall detector, which publish at the same instants, share one evaluation
        self.DeclareVectorOutputPort("feet", 13, self._calc, {self.all_input_ports_ticket()})
        # discrete state: the last time each foot touched the floor, s (updated every period_s)
        self._last = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("time_without_contact", 2, self._calc_without)

    def _update(self, context, state):
        last = context.get_discrete_state(self._last).get_value().copy()
        results: ContactResults = self.get_input_port(0).Eval(context)
        touching = {self._foot(results.point_pair_contact_info(i))[0] for i in range(results.num_point_pair_contacts())}
        for k in range(2):
            if k in touching:
                last[k] = context.get_time()
        state.get_mutable_vector(self._last).SetFromVector(last)

    def _calc_without(self, context, output: BasicVector):
        output.SetFromVector(context.get_time() - context.get_discrete_state(self._last).get_value())

    def _foot(self, info) -> tuple:
        """(foot index 0 left / 1 right, or None for another body; the sign of the force on it, the
        contact force being on body B)."""
        k = self._feet.get(info.bodyB_index())
        return (k, 1.0) if k is not None else (self._feet.get(info.bodyA_index()), -1.0)

    def _calc(self, context, output: BasicVector):
        # one pass in plain floats: this runs every fall check, and numpy's per-call cost on
        # arrays of three dominated it
        results: ContactResults = self.get_input_port(0).Eval(context)
        force = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]  # on each foot, world frame, N
        moment = [[0.0, 0.0], [0.0, 0.0]]  # sum of f_z x (x, y) over its points, N*m
        points, other = [0, 0], 0
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            k, sign = self._foot(info)
            if k is None:
                other += 1
                continue
            fx, fy, fz = (sign * c for c in info.contact_force())
            px, py, _ = info.contact_point()
            f = force[k]
            f[0] += fx
            f[1] += fy
            f[2] += fz
            moment[k][0] += fz * px
            moment[k][1] += fz * py
            points[k] += 1
        out = np.empty(13)
        for k in range(2):
            fz = force[k][2]
            cop = (moment[k][0] / fz, moment[k][1] / fz) if fz > 1e-9 else (np.nan, np.nan)
            out[6 * k : 6 * k + 6] = (*force[k], *cop, points[k])
        out[12] = other
        output.SetFromVector(out)
