"""Section IV's procedure beside the simultaneous optimizer, from one config, in one run.

Runs `biped-drake optimize --method paper --json` (the K grid on Dask, --workers processes) and
`biped-drake optimize --method simultaneous --rest-angles rule --json` (the same rest-angle
rule, section V) one after the other, each in its own process, and prints for each: J (the
evaluator's), K, the durations, the evaluator's verdict (both modes) and the wall time, or, when
no step is found, the closest point, its binding constraint and violation. When the paper finds
a step and the simultaneous J is not the lower, the simultaneous solve is run once more from the
paper's step (--warm-start) and both are printed. The gait files go to --out (not committed).
Usage: python benchmarks/paper_procedure.py [--config configs/paper.yaml] [--workers 2] [--out results/paper_procedure]
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path


def optimize(label: str, *args: str) -> dict:
    """One `biped-drake optimize ... --json` in its own process: its JSON, exit code and wall time."""
    start = time.perf_counter()
    r = subprocess.run(
        [sys.executable, "-m", "biped_drake", "optimize", *args, "--json"], capture_output=True, text=True
    )
    wall = time.perf_counter() - start
    lines = r.stdout.strip().splitlines()
    if not lines:
        sys.exit(f"{label}: exit {r.returncode} and no JSON; stderr ends:\n{r.stderr[-3000:]}")
    out = json.loads(lines[-1])
    out["exit_code"], out["process_wall_s"] = r.returncode, wall
    errors = [line for line in r.stderr.splitlines() if line.startswith("error:")]
    out["stderr_errors"] = errors
    return out


def show(label: str, r: dict) -> None:
    if "closest" in r:
        c = r["closest"]
        k = c["springs"]["stiffness_Nm_per_rad"]
        d = c["durations_s"]
        print(
            f"{label}: no step (exit {r['exit_code']}), {r['process_wall_s']:.0f} s; closest point: K ankle/knee/hip "
            f"{k['ankle_pitch']:.3f}/{k['knee']:.3f}/{k['hip_pitch']:.3f} N*m/rad, durations {d[0]:.2f}/{d[1]:.2f}/"
            f"{d[2]:.2f} s, J (optimizer) {c['J_optimizer']:.4f}, binding '{c['binding_constraint']}' by "
            f"{c['violation']:.3g}"
        )
        for t in c.get("durations_tried") or []:
            line = f"  durations {'/'.join(f'{v:.2f}' for v in t['durations_s'])} s: "
            if "feasible_points" in t:
                line += f"{t['feasible_points']} of {t['grid_points']} K points feasible (ZMP relaxed)"
            else:
                line += f"feasible {t['feasible']}"
            print(line)
        return
    k = r["springs"]["stiffness_Nm_per_rad"]
    d = r["durations_s"]
    ev = r["evaluation"]
    print(
        f"{label}: J {r['J']:.4f} (evaluator; optimizer {r['J_optimizer']:.4f}), K ankle/knee/hip "
        f"{k['ankle_pitch']:.3f}/{k['knee']:.3f}/{k['hip_pitch']:.3f} N*m/rad, durations {d[0]:.2f}/{d[1]:.2f}/"
        f"{d[2]:.2f} s, evaluator feasible {ev['feasible']}"
        + ("" if ev["feasible"] else f" (first failing check {ev['first_failing_check']})")
        + f", optimizer {r['wall_time_s']:.0f} s, process {r['process_wall_s']:.0f} s"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="configs/paper.yaml")
    ap.add_argument(
        "--workers", type=int, default=None, help="Dask workers of the paper's K grid (default one per core)"
    )
    ap.add_argument("--out", default="results/paper_procedure")
    args = ap.parse_args()
    out = Path(args.out)
    common = ["--config", args.config, "--out", str(out)]
    workers = [] if args.workers is None else ["--workers", str(args.workers)]
    paper = optimize("paper", "--method", "paper", *common, *workers)
    show("paper (section IV, Fig. 4)", paper)
    simultaneous = optimize("simultaneous", "--method", "simultaneous", "--rest-angles", "rule", *common)
    show("simultaneous --rest-angles rule", simultaneous)
    if "J" in paper and "J" in simultaneous:
        lower = "simultaneous" if simultaneous["J"] < paper["J"] else "paper"
        print(f"lower J: {lower} (simultaneous / paper = {simultaneous['J'] / paper['J']:.3f})")
        if lower == "paper":  # a finding: the simultaneous solve from the paper's step too
            warm = optimize(
                "simultaneous from the paper's step",
                "--method",
                "simultaneous",
                "--rest-angles",
                "rule",
                "--warm-start",
                paper["gait_file"],
                "--config",
                args.config,
                "--out",
                str(out / "from_paper"),
            )
            show("simultaneous --rest-angles rule, warm-started from the paper's step", warm)
    return 0


if __name__ == "__main__":
    sys.exit(main())
