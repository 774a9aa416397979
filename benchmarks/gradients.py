"""One exact gradient of the step problem (J per phase, every constraint, their 48-column Jacobian), three ways.

- one pass: all 48 tangents through every phase (`jax.jacfwd` of the whole step, the first design);
- per phase, one device: each phase carries only its own columns' tangents (`design.batched.exact.ExactStep`);
- per phase, two devices: the same, the SSP and the DSPs at once (the default on a machine with 2+ cores).

Also the forward-difference batch (the model at x and at x plus each of 48 steps, numpy). The four
are interleaved --repeats times in one process at a point near the committed warm start; medians
and ratios to the default. The Jacobians are checked equal to 1e-9 of their scale first.
Usage: python benchmarks/gradients.py [--repeats 30]
"""

import argparse
import copy
import statistics
import time
from pathlib import Path

import numpy as np

from biped_drake.config import load_config
from biped_drake.design.optimizer.step_models import StepModels
from biped_drake.design.optimizer.warm_start import load_warm_start

WARM = Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args()

    import jax
    import jax.numpy as jnp

    from biped_drake.design.batched.exact import ExactStep
    from biped_drake.model.arrays import trapezoid

    models = StepModels(load_config())
    ws = load_warm_start(WARM)
    st = models.shooting(models.springs("linear"), ws["durations_s"], free_rest_angles=True)
    x = np.asarray(ws["parameters"], float) + 0.01 * np.random.default_rng(5).standard_normal(st.layout.size)
    n = x.size

    def values(x, margin):
        s = copy.copy(st)
        s.zmp_margin = margin
        phases = s.phases(x[None])
        J = jnp.stack([trapezoid(s.cost_rate(ph), ph.time)[0] for ph in phases])
        out = jnp.concatenate([J, s.constraints_from_phases(phases)[1][0]])
        return out, out

    one_pass_program = jax.jit(jax.jacfwd(values, has_aux=True))

    def one_pass():
        jac, value = one_pass_program(jnp.asarray(x), jnp.asarray(st.zmp_margin))
        return np.asarray(value), np.asarray(jac)

    two = st.exact_step()
    one = ExactStep(st)
    one.devices = (jax.devices("cpu")[0],) * 2

    def per_phase(step):
        def run():
            J, g, dJ, dg = step(x)
            return np.r_[J, g], np.vstack([dJ, dg])

        return run

    X = np.vstack([x, x + 1e-6 * np.eye(n)])

    def forward_differences():
        return st.outputs(X)

    ways = {
        "forward differences (49-row numpy batch)": forward_differences,
        "one pass, all 48 tangents": one_pass,
        "per phase, one device": per_phase(one),
        f"per phase, {len({d.id for d in two.devices})} device(s) (default)": per_phase(two),
    }
    start = time.perf_counter()
    results = {name: f() for name, f in ways.items() if name != next(iter(ways))}
    print(f"trace and compile (or load from JAX's cache): {time.perf_counter() - start:.1f} s")
    ref_value, ref_jac = results["one pass, all 48 tangents"]
    scale = 1.0 + np.max(np.abs(ref_jac))
    for name, (value, jac) in results.items():
        err = float(np.max(np.abs(jac - ref_jac)) / scale)
        if err > 1e-9 or float(np.max(np.abs(value - ref_value))) > 1e-9:
            raise SystemExit(f"error: '{name}' differs from the one-pass Jacobian by {err:.1e} of its scale")
    times = {name: [] for name in ways}
    for _ in range(args.repeats):
        for name, f in ways.items():
            t = time.perf_counter()
            f()
            times[name].append(time.perf_counter() - t)
    default = statistics.median(times[list(ways)[-1]])
    print(f"one gradient at {n} parameters and {ref_jac.shape[0]} outputs, median of {args.repeats}, interleaved:")
    for name, ts in times.items():
        m = statistics.median(ts)
        print(f"  {name}: {1e3 * m:.1f} ms ({m / default:.2f} x the default)")


if __name__ == "__main__":
    main()
