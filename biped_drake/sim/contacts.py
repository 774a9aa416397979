"""Per-foot contact force and centre of pressure from the plant's contact results."""

from __future__ import annotations

import math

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
        left, right = self._touching(self._results.Eval(context))
        if left or right:
            last = state.get_mutable_vector(self._last)
            t = context.get_time()
            if left:
                last.SetAtIndex(0, t)
            if right:
                last.SetAtIndex(1, t)

    def _calc_without(self, context, output: BasicVector):
        output.SetFromVector(context.get_time() - context.get_discrete_state(self._last).get_value())

    def _touching(self, results: ContactResults) -> tuple[bool, bool]:
        """Whether each foot has a contact, left then right."""
        feet, info_at = self._feet, results.point_pair_contact_info
        left = right = False
        for i in range(results.num_point_pair_contacts()):
            info = info_at(i)
            k = feet.get(int(info.bodyB_index()))
            if k is None:
                k = feet.get(int(info.bodyA_index()))
                if k is None:
                    continue
            if k:
                right = True
            else:
                left = True
            if left and right:
                break
        return left, right

    def _calc(self, context, output: BasicVector):
        # one pass in plain floats (the contact's vectors as lists, the bodies as ints, the sums as
        # locals): this runs every fall check, and every pybind call and numpy scalar costs
        results: ContactResults = self._results.Eval(context)
        feet, info_at = self._feet, results.point_pair_contact_info
        # force on each foot (world frame, N), sum of f_z x (x, y) over its points (N*m), points
        lx = ly = lz = lmx = lmy = rx = ry = rz = rmx = rmy = 0.0
        left = right = other = 0
        for i in range(results.num_point_pair_contacts()):
            info = info_at(i)
            # the contact force is on body B: a foot as body A takes minus it
            k = feet.get(int(info.bodyB_index()))
            if k is None:
                k = feet.get(int(info.bodyA_index()))
                if k is None:
                    other += 1
                    continue
                fx, fy, fz = info.contact_force().tolist()
                fx, fy, fz = -fx, -fy, -fz
            else:
                fx, fy, fz = info.contact_force().tolist()
            px, py, _ = info.contact_point().tolist()
            if k:
                rx += fx
                ry += fy
                rz += fz
                rmx += fz * px
                rmy += fz * py
                right += 1
            else:
                lx += fx
                ly += fy
                lz += fz
                lmx += fz * px
                lmy += fz * py
                left += 1
        cop_left = (lmx / lz, lmy / lz) if lz > 1e-9 else (math.nan, math.nan)
        cop_right = (rmx / rz, rmy / rz) if rz > 1e-9 else (math.nan, math.nan)
        output.SetFromVector([lx, ly, lz, *cop_left, left, rx, ry, rz, *cop_right, right, other])
