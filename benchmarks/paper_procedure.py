"""Section IV's procedure beside the simultaneous optimizer, from one config, in one run.

Runs `biped-drake optimize --method paper --json` (the K grid on Dask, --workers processes) and
`biped-drake optimize --method simultaneous --rest-angles rule --json` (the same rest-angle
rule, section V) one after the other, each in its own process, and prints for each: J (the
evaluator's), K, the durations, the evaluator's verdict (both modes) and the wall time, or, when
no step is found, the closest point, its binding constraint and violation. When the paper finds
a step and the simultaneous J is not the lower, the simultaneous solve is run once more from the
paper's step (--warm-start) and both are printed. The gait files go to --out (not committed).
--point ANKLE,KNEE,HIP: instead, that one K (N*m/rad) at the config's durations under each reading
of the SSP stage (`optimization.paper_procedure`: ssp_solve x cross_rows), in this process: the
SSP's violation and binding constraint, the cross-iteration's rounds and last change, the
point's J and worst violation with ZMP relaxed, its worst row with the ZMP enforced, and the time.
Usage: python benchmarks/paper_procedure.py [--config configs/paper.yaml] [--workers 2] [--out results/paper_procedure]
       python benchmarks/paper_procedure.py --point 0,1,0 [--config configs/paper.yaml]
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


def schedules(tried) -> None:
    """Each duration schedule tried: its feasible K points and its least-violating point."""
    for t in tried or []:
        line = f"  durations {'/'.join(f'{v:.2f}' for v in t['durations_s'])} s: "
        if "feasible_points" not in t:
            print(line + f"feasible {t['feasible']}")
            continue
        line += f"{t['feasible_points']} of {t['grid_points']} K points feasible (ZMP relaxed), "
        line += f"{t['ssp_feasible_points']} with the SSP's rows met"
        points = t.get("points") or []
        if points:
            p = min(points, key=lambda q: q["violation"])
            k = "/".join(f"{v:.3f}" for v in p["K_Nm_per_rad"])
            line += f"; least violation at K {k} N*m/rad: '{p['worst']}' by {p['violation']:.3g} (J {p['J']:.4f})"
        if t.get("J") is not None:
            line += f"; lowest feasible J {t['J']:.4f}"
        if t.get("zmp_failing_phases"):
            line += f"; its ZMP fails in {', '.join(t['zmp_failing_phases'])}: '{t['zmp_worst']}' by {t['zmp_violation']:.3g}"
        print(line)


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
        schedules(c.get("durations_tried"))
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
    schedules(r.get("durations_tried"))


def one_point(config_path: str, k: list[float]) -> None:
    """One K grid point under each reading of the SSP stage, at the config's durations."""
    import dataclasses as dc

    import numpy as np

    from biped_drake.config import PITCH_JOINTS, load_config
    from biped_drake.design.optimizer.paper_procedure import solve_k_point
    from biped_drake.design.optimizer.step_models import StepModels, solution_at, zmp_failing_phases

    config = load_config(config_path)
    t = config.timing
    durations = (t.t3_s - t.t1_s, t.t4_s - t.t3_s, t.t5_s - t.t4_s)
    models = StepModels(config)
    readings = [
        ("cross_iteration", "all_but_other"),
        ("cross_iteration", "nonsliding"),
        ("cross_iteration_then_joint", "all_but_other"),
        ("joint_then_cross_iteration", "all_but_other"),
    ]
    print(f"K {'/'.join(f'{v:g}' for v in k)} N*m/rad (ankle/knee/hip), durations {durations} s")
    for ssp_solve, rows in readings:
        pp = config.optimization.paper_procedure
        models.config.optimization.paper_procedure = dc.replace(pp, ssp_solve=ssp_solve, cross_rows=rows)
        r = solve_k_point(models, k, durations, False, config.optimization.solver)
        springs = models.springs("linear", dict(zip(PITCH_JOINTS, k)))
        st = models.shooting(springs, durations)
        m = solution_at(st, np.asarray(r["x"]), enforce_zmp=False)
        z = solution_at(st, np.asarray(r["x"]), enforce_zmp=True)
        ssp, c, j = r["ssp"], r["ssp"]["cross_iteration"], r["ssp"]["joint_solve"]
        line = f"  {ssp_solve}, {rows}: SSP violation {ssp['ssp_violation']:.2e} ({ssp['ssp_worst']})"
        if c is not None:
            line += f"; cross-iteration {c['rounds']} rounds, last change {c['last_change_rad']:.1e} rad, "
            line += f"its violation {c['violation']:.2e} ({c['worst']})"
        if j is not None:
            line += f"; joint solve's {j['violation']:.2e}"
        line += f"; point J {m.J:.4f}, worst {m.violation:.2e} ({m.worst})"
        line += f"; with the ZMP enforced worst {z.violation:.3g} ({z.worst}), failing in {zmp_failing_phases(st, np.asarray(r['x']))}"
        print(line + f"; {r['wall_time_s']:.0f} s")
        models.config.optimization.paper_procedure = pp


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="configs/paper.yaml")
    ap.add_argument(
        "--workers", type=int, default=None, help="Dask workers of the paper's K grid (default one per core)"
    )
    ap.add_argument("--out", default="results/paper_procedure")
    ap.add_argument("--point", default=None, help="ANKLE,KNEE,HIP: one K under each reading of the SSP stage")
    args = ap.parse_args()
    if args.point:
        one_point(args.config, [float(v) for v in args.point.split(",")])
        return 0
    out = Path(args.out)
    common = ["--config", args.config, "--out", str(out)]
    workers = [] if args.workers is None else ["--workers", str(args.workers)]
    paper = optimize("paper", "--method", "paper", *common, *workers)
    out.mkdir(parents=True, exist_ok=True)
    (out / "paper.json").write_text(json.dumps(paper))  # every grid point's record, for a second look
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
