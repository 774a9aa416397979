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
        self._world = plant.world_body().index()
        floor = [b for b in plant.GetBodyIndices(plant.world_body().model_instance())]
        self._ground = set(floor) | {self._world}
        self.DeclareAbstractInputPort("contact_results", plant.get_contact_results_output_port().Allocate())
        # computed from the contact results only (not this System's state), so the discrete update
        # and the fall detector share one evaluation per plant step
        self.DeclareVectorOutputPort("feet", 13, self._calc, {self.all_input_ports_ticket()})
        # discrete state: the last time each foot touched the floor, s (updated every period_s)
        self._last = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("time_without_contact", 2, self._calc_without)

    def _update(self, context, state):
        feet = self.get_output_port(0).Eval(context)
        last = context.get_discrete_state(self._last).get_value().copy()
        for k in range(2):
            if feet[6 * k + 5] > 0:
                last[k] = context.get_time()
        state.get_mutable_vector(self._last).SetFromVector(last)

    def _calc_without(self, context, output: BasicVector):
        output.SetFromVector(context.get_time() - context.get_discrete_state(self._last).get_value())

    def _calc(self, context, output: BasicVector):
        results: ContactResults = self.get_input_port(0).Eval(context)
        out = np.zeros(13)
        moment = np.zeros((2, 2))
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            f = info.contact_force()  # on B, world frame
            p = info.contact_point()
            for body, sign in ((b, 1.0), (a, -1.0)):
                if body in self._feet:
                    k = self._feet[body]
                    out[6 * k : 6 * k + 3] += sign * f
                    moment[k] += sign * f[2] * p[:2]
                    out[6 * k + 5] += 1
                    break
            else:
                out[12] += 1
        for k in range(2):
            fz = out[6 * k + 2]
            out[6 * k + 3 : 6 * k + 5] = moment[k] / fz if fz > 1e-9 else np.nan
        output.SetFromVector(out)
