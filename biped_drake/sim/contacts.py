"""Per-foot contact force and centre of pressure from the plant's contact results."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector

from biped_drake.config import LEGS
from biped_drake.model.leaf import PyLeafSystem


class FootContacts(PyLeafSystem):
    """Contact results -> per foot [f_x, f_y, f_z (N, on the foot, world), CoP x, y (m), points]
    for left then right, and a last entry: the number of contacts on any other body; and
    `time_without_contact` (2, s) since each foot last touched the floor, and `last_contact` (2, s)
    the time it did (the state itself, an output Drake computes in C++)."""

    def __init__(self, plant, model, period_s: float = 1e-3):
        super().__init__()
        self._feet = {int(plant.GetBodyByName(f"{leg}_foot", model).index()): i for i, leg in enumerate(LEGS)}
        # the port kept: it is read every period, and each lookup is a pybind call
        self._results = self.DeclareAbstractInputPort(
            "contact_results", plant.get_contact_results_output_port().Allocate()
        )
        # computed from the contact results only (not this System's state), so the logger and the
        # fall detector, which publish at the same instants, share one evaluation
        self.DeclareVectorOutputPort("feet", 13, self._calc, {self.all_input_ports_ticket()})
        # discrete state: the last time each foot touched the floor, s (updated every period_s)
        self._last = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("time_without_contact", 2, self._calc_without)
        self.DeclareStateOutputPort("last_contact", self._last)

    def _update(self, context, state):
        # the update starts from the current values: only a touching foot's entry changes
        touching = self._touching(self._results.Eval(context))
        if touching[0] or touching[1]:
            last = state.get_mutable_vector(self._last)
            for k in range(2):
                if touching[k]:
                    last.SetAtIndex(k, context.get_time())

    def _calc_without(self, context, output: BasicVector):
        output.SetFromVector(context.get_time() - context.get_discrete_state(self._last).get_value())

    def _touching(self, results: ContactResults) -> list:
        """Whether each foot has a contact, left then right."""
        touching = [False, False]
        feet = self._feet
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            k = feet.get(int(info.bodyB_index()))
            if k is None:
                k = feet.get(int(info.bodyA_index()))
            if k is not None:
                touching[k] = True
                if touching[1 - k]:
                    break
        return touching

    def _calc(self, context, output: BasicVector):
        # one pass in plain floats (the contact's vectors as lists, the bodies as ints): this runs
        # every fall check, and numpy scalars and the pybind index types cost more than the sums
        results: ContactResults = self._results.Eval(context)
        feet = self._feet
        force = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]  # on each foot, world frame, N
        moment = [[0.0, 0.0], [0.0, 0.0]]  # sum of f_z x (x, y) over its points, N*m
        points, other = [0, 0], 0
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            # the contact force is on body B: a foot as body A takes minus it
            k, sign = feet.get(int(info.bodyB_index())), 1.0
            if k is None:
                k, sign = feet.get(int(info.bodyA_index())), -1.0
                if k is None:
                    other += 1
                    continue
            fx, fy, fz = info.contact_force().tolist()
            px, py, _ = info.contact_point().tolist()
            fx, fy, fz = sign * fx, sign * fy, sign * fz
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
