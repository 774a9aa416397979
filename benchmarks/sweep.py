"""The sweep engine's speedup: 8 points (floor stiffness x drive type, 3 sagittal steps per walk,
both modes, the committed warm start's Gait), on a LocalCluster of 1 worker and of 2, one thread
each. Prints the wall times, the speedup (about 1.7 or more expected on 2 cores) and whether the
two tables agree to the bit.

  python benchmarks/sweep.py [--steps 3]
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from simulate import walking_gait

from biped_drake.analysis.sweep import NUMBERS, load_spec, run_sweep
from biped_drake.config import load_config

ROOT = Path(__file__).resolve().parent.parent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        gait, _ = walking_gait(load_config()).save(tmp / "gait")
        spec = tmp / "spec.yaml"
        spec.write_text(
            f"base: {ROOT / 'configs' / 'paper.yaml'}\ngait: {gait}\ncombine: grid\naxes:\n"
            "  floor: {foot.point_contact_stiffness_N_per_m: [5.0e+5, 1.0e+6, 2.0e+6, 4.0e+6]}\n"
            "  drive: {motor.drive: [pwm, pwm_regenerative]}\n"
            f"steps: {args.steps}\n"
        )
        runs = {}
        for workers in (1, 2):
            start = time.perf_counter()
            result = run_sweep(
                load_spec(spec), tmp / f"out{workers}", workers=workers, progress=False, log=lambda m: None
            )
            runs[workers] = (time.perf_counter() - start, result)
            point_s = statistics.median(result["table"]["wall_time_s"])
            print(
                f"{workers} worker(s): {result['computed']} points in {runs[workers][0]:.1f} s wall "
                f"(cluster start included), median {point_s:.1f} s per point, {result['failed']} failed"
            )
        t1, r1 = runs[1]
        t2, r2 = runs[2]
        same = all(r1["table"][c].equals(r2["table"][c]) for c in NUMBERS)
        print(f"speedup 2 workers / 1 worker: {t1 / t2:.2f} (one run each, same machine); tables equal: {same}")


if __name__ == "__main__":
    main()
