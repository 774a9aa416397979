"""Command-line interface: `biped-drake COMMAND --help` (also `python -m biped_drake`).

Exit codes: 0 success; 2 bad input (config, arguments, unreachable posture); 3 no feasible
result (a failed solve); 4 the robot fell.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
from pathlib import Path

from biped_drake.design import METHODS

EXIT_BAD_INPUT = 2
EXIT_INFEASIBLE = 3
EXIT_FELL = 4


class CliError(Exception):
    def __init__(self, message: str, code: int = EXIT_BAD_INPUT):
        super().__init__(message)
        self.code = code


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text} must be a positive number")
    return value


def _sway(text: str):
    return "optimal" if text == "optimal" else _positive_float(text)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="biped-drake",
        description="Design, optimize, simulate and evaluate the semi-active biped on Drake.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    stand = sub.add_parser("stand", help="hold posture 1 under PD + gravity feedforward and report drift and slip",
                           description="Simulate the biped standing in posture 1 (both feet flat, l_step / 2 apart) "
                                       "under PD + static feedforward, and report fall, drift, slip and speed.")
    stand.add_argument("--config", default=None, help="YAML config (default: configs/paper.yaml)")
    stand.add_argument("--dim", choices=("sagittal", "3d"), default="3d", help="model dimension (default 3d)")
    stand.add_argument("--springs", choices=("none", "linear", "composite"), default=None,
                       help="spring model (default: the config's springs.mode)")
    stand.add_argument("--duration", type=_positive_float, default=3.0, help="simulated time, s (default 3)")
    stand.add_argument("--out", default=None, help="folder for stand.json and stand.png (written atomically)")
    stand.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    stand.add_argument("--meshcat", action="store_true", help="show the run in Meshcat (localhost)")
    stand.add_argument("--html", default=None, help="write a standalone Meshcat recording to this file")
    stand.set_defaults(run=_cmd_stand)

    opt = sub.add_parser("optimize", help="optimal step and spring constants (section IV), checked by the evaluator",
                         description="Solve one semi-active step and its spring constants (section IV), check it with "
                                     "the independent evaluator (the plant's dynamics at 10x resampling), and save the "
                                     "Gait (.npz + .yaml, atomic). Methods: simultaneous (every phase, K and the rest "
                                     "angles in one program, ZMP enforced; default), paper (section IV's K grid and "
                                     "phase-by-phase solve). Exit 3 when no feasible step is found.")
    opt.add_argument("--config", default=None, help="YAML config (default: configs/paper.yaml)")
    opt.add_argument("--method", choices=METHODS, default="simultaneous",
                     help="optimizer (default simultaneous)")
    opt.add_argument("--solver", choices=("snopt", "ipopt"), default=None, help="NLP solver (default: optimization.solver)")
    opt.add_argument("--springs", choices=("linear", "composite"), default="linear", help="spring model (default linear)")
    opt.add_argument("--seed", type=int, default=0, help="seed of the multi-start noise (default 0)")
    opt.add_argument("--starts", type=int, default=1, help="number of starts (default 1)")
    opt.add_argument("--rest-angles", choices=("free", "rule"), default=None,
                     help="spring rest angles: decision variables or section V's rule (default: free for "
                          "simultaneous, rule for paper, as the paper writes it)")
    opt.add_argument("--warm-start", default=None,
                     help="a Gait .npz (or a warm-start .yaml, e.g. configs/warm_starts/paper_linear.yaml) whose "
                          "parameters and durations start the solve")
    opt.add_argument("--cost", choices=("torque_squared", "electrical"), default=None,
                     help="objective: the paper's integral of |tau_a|^2, or the step's supply energy through the "
                          "motor drive model (default: optimization.cost)")
    opt.add_argument("--out", default="results", help="folder for the gait files (default results)")
    opt.add_argument("--json", action="store_true", help="print the result as one JSON object")
    opt.set_defaults(run=_cmd_optimize)

    for name, helptext in (("simulate", "walk a Gait for N steps in simulation and measure energy, CoT and ZMP"),
                           ("compare", "walk a Gait semi-active and powered, and write the report (Fig. 6, Table III)")):
        p = sub.add_parser(name, help=helptext, description=helptext + ". Exit 4 if the robot falls.")
        p.add_argument("--config", default=None, help="YAML config (default: configs/paper.yaml)")
        p.add_argument("--gait", required=True, help="Gait file (.npz or .yaml) from `biped-drake optimize`")
        p.add_argument("--dim", choices=("sagittal", "3d"), default="sagittal",
                       help="model dimension (default sagittal; 3d: lateral sway added, "
                            "the passive leg's roll and yaw powered, README)")
        p.add_argument("--steps", type=int, default=10, help="number of steps (default 10)")
        p.add_argument("--gait3d", default=None, help="3D gait file from `biped-drake frontal` (with --dim 3d; "
                                                      "default: built from --gait)")
        p.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
        if name == "simulate":
            p.add_argument("--mode", choices=("semi-active", "powered"), default="semi-active",
                           help="semi-active (springs, passive leg off) or powered (no springs, all motors on)")
            p.add_argument("--meshcat", action="store_true", help="show the run in Meshcat (localhost)")
            p.add_argument("--html", default=None, help="write a standalone Meshcat recording to this file")
            p.set_defaults(run=_cmd_simulate)
        else:
            p.add_argument("--out", required=True, help="folder for report.md, report.html, PNGs and metrics.json")
            p.set_defaults(run=_cmd_compare)
    fr = sub.add_parser("frontal", help="the 3D gait of a Gait: lateral sway, 3D feedforward, frontal springs, checked",
                        description="Build the 3D gait of a sagittal Gait (lateral sway over the stance foot, the pose "
                                    "by IK on the 12-DOF plant with the feet square, torques and foot wrenches by a QP "
                                    "per sample, the roll and yaw springs designed on it), check it with the 3D "
                                    "evaluator (friction, ZMP, clearance, periodicity) and save it (.npz + .yaml, "
                                    "atomic). Exit 3 if a mode fails the evaluator (the file is still written, marked).")
    fr.add_argument("--config", default=None, help="YAML config (default: configs/paper.yaml)")
    fr.add_argument("--gait", required=True, help="Gait file (.npz or .yaml) from `biped-drake optimize`")
    fr.add_argument("--sway", type=_sway, default=None,
                    help="pelvis sway over the stance foot, m (default 0.04, design.frontal.SWAY_AMPLITUDE_M), or 'optimal': the least-effort "
                         "sway in [0.02, 0.06] m that passes the 3D evaluator with the configured ZMP margin")
    fr.add_argument("--frontal-springs", choices=("designed", "config"), default="designed",
                    help="roll and yaw springs: designed on the 3D motion (default) or the config's")
    fr.add_argument("--out", default="results", help="folder for gait3d.npz / gait3d.yaml (default results)")
    fr.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    fr.set_defaults(run=_cmd_frontal)

    en = sub.add_parser("energy", help="the energy study: readings (damping, drive type) x powered baselines",
                        description="For each reading config: the optimal step, then the walk semi-active and "
                                    "powered (baselines a: the Gait's feedforward, c: open-chain feedforward), "
                                    "sagittal. Prints the table (energy per step, ratio, C_et, |mechanical| ratio) "
                                    "and writes energy.md, energy.json and a per-joint, per-cause attribution "
                                    "figure per reading.")
    en.add_argument("--readings", nargs="+", default=None,
                    help="reading configs (default: configs/paper.yaml and every configs/readings/*.yaml but "
                         "ankles_8cm_apart, which has no step at the paper's timing)")
    en.add_argument("--steps", type=int, default=10, help="steps per walk (default 10)")
    en.add_argument("--out", default="results/energy", help="output folder (default results/energy)")
    en.set_defaults(run=_cmd_energy)
    return parser


def _cmd_energy(args) -> int:
    from biped_drake.analysis.study import DEFAULT_READINGS, main_study

    if args.steps < 1:
        raise CliError(f"--steps = {args.steps}: must be >= 1")
    root = Path(__file__).resolve().parent.parent
    readings = args.readings or list(DEFAULT_READINGS)
    for r in readings:  # every config is read and checked before any work
        _load(r if Path(r).is_absolute() or Path(r).exists() else root / r)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise CliError(f"--out {out}: cannot write there ({e.strerror})") from None
    return main_study([r if Path(r).exists() else str(root / r) for r in readings], steps=args.steps, out=out,
                      root=Path.cwd())


def _cmd_frontal(args) -> int:
    from biped_drake.design.frontal import (
        PASSIVE_POWERED_3D,
        SWAY_AMPLITUDE_M,
        FrontalError,
        SwayUnreachable,
        build_gait_3d,
        optimize_sway,
        posture_rolls_vs_table_ii,
    )
    from biped_drake.design.frontal_wrench import evaluate_gait_3d
    from biped_drake.gait import _plain

    config = _load(args.config)
    gait = _load_gait(args.gait)
    sway = args.sway if args.sway is not None else SWAY_AMPLITUDE_M
    kw = dict(swing_powered=gait.passive_motors(0), passive_powered=PASSIVE_POWERED_3D, frontal_springs=args.frontal_springs)
    tries = None
    try:
        if sway == "optimal":
            sway, g3, tries = optimize_sway(gait, config, progress=not args.json, **kw)
        else:
            g3 = build_gait_3d(gait, config, amplitude_m=sway, **kw)
    except SwayUnreachable as e:
        given = args.sway if args.sway is not None else sway
        raise CliError(f"--sway = {given}{'' if given == 'optimal' else ' m'}: {e}") from None
    except FrontalError as e:
        raise CliError(str(e), EXIT_INFEASIBLE) from None
    evaluation = {m.replace("-", "_"): evaluate_gait_3d(gait, g3, config, m) for m in ("semi-active", "powered")}
    if tries is not None:
        g3.info["sway_tries"] = [{"sway_m": a, "J": j, "passes": ok, "failing": why} for a, j, ok, why in tries]
    g3.info["rolls_vs_table_ii"] = rolls = posture_rolls_vs_table_ii(gait, g3, config)
    npz, _ = g3.save(Path(args.out) / "gait3d", gait, evaluation)
    k = g3.springs.stiffness
    summary = {"gait3d_file": str(npz), "sway_amplitude_m": sway, "frontal_springs": args.frontal_springs,
               "springs_Nm_per_rad": {j: k[j] for j in ("hip_roll", "ankle_roll", "hip_yaw")},
               "J": g3.info["J"], "J_without_frontal_springs": g3.info.get("J_without_frontal_springs"),
               "rolls_vs_table_ii": rolls, "evaluation": evaluation}
    if tries is not None:
        summary["sway_tries"] = g3.info["sway_tries"]
    if args.json:
        print(json.dumps(_plain(summary)))
    else:
        print(f"3D gait: sway {100 * sway:.1f} cm, frontal springs hip roll/ankle roll/hip yaw = "
              f"{k['hip_roll']:.3f}/{k['ankle_roll']:.3f}/{k['hip_yaw']:.3f} N*m/rad ({args.frontal_springs}), "
              f"int u^2 dt semi-active {g3.info['J']['semi-active']:.4f}, powered {g3.info['J']['powered']:.4f} N^2*m^2*s; wrote {npz}")
        for posture, row in rolls.items():
            print(f"  {posture}: " + ", ".join(f"{sym} {v['ours_deg']:.1f} deg (Table II {v['table_ii_deg']:.1f}, "
                                               f"{v['difference_deg']:+.1f})" for sym, v in row.items()))
        for mode, r in evaluation.items():
            print(f"  {mode.replace('_', '-')}: feasible {r['feasible']}: friction {r['max_friction_ratio']:.3f}, "
                  f"ZMP margin {1e3 * r['min_zmp_margin_m']:.2f} mm, clearance {1e3 * r['min_clearance_m']:.2f} mm, "
                  f"periodicity {r['periodicity_error_rad']:.1e}, passive torque {100 * r['max_passive_torque_ratio']:.1f} % of peak")
    failing = [m for m, r in evaluation.items() if not r["feasible"]]
    for mode in failing:
        print(f"error: the 3D gait fails the evaluator in {mode.replace('_', '-')} mode: "
              f"{evaluation[mode]['first_failing_check']}; saved as {npz}, marked infeasible", file=sys.stderr)
    return EXIT_INFEASIBLE if failing else 0


def _gait3d(args, gait, config):
    """With --dim 3d: the 3D gait file named by --gait3d (checked against the Gait), else the Gait3D
    built from the Gait at the default sway; None in the sagittal plane."""
    if not getattr(args, "gait3d", None):
        if getattr(args, "dim", "sagittal") != "3d":
            return None
        from biped_drake.design.frontal import FrontalError, walking_gait_3d
        try:
            return walking_gait_3d(gait, config)
        except FrontalError as e:
            raise CliError(f"--dim 3d: the Gait's 3D gait cannot be built: {e}") from None
    if args.dim != "3d":
        raise CliError("--gait3d needs --dim 3d")
    from biped_drake.gait3d import Gait3D
    from biped_drake.gait import GaitFileError
    try:
        return Gait3D.load(args.gait3d, gait)
    except GaitFileError as e:
        raise CliError(str(e)) from None


def _load(path):
    from biped_drake.config import load_config
    return load_config(path)


def _meshcat(args):
    if not (getattr(args, "meshcat", False) or getattr(args, "html", None)):
        return None
    from pydrake.geometry import StartMeshcat
    meshcat = StartMeshcat()
    print(f"Meshcat: {meshcat.web_url()}", file=sys.stderr)
    return meshcat


def _save_html(meshcat, path):
    if meshcat is not None and path:
        from biped_drake.io import write_atomic
        write_atomic(path, meshcat.StaticHtml())
        print(f"wrote {path}", file=sys.stderr)


def _cmd_stand(args) -> int:
    from biped_drake.sim.standing import run_standing
    from biped_drake.io import write_json

    config = _load(args.config)
    meshcat = _meshcat(args)
    result = run_standing(config, dim=args.dim, springs=args.springs, duration_s=args.duration, meshcat=meshcat)
    m = result.metrics
    if args.out:
        from biped_drake.analysis.plots import plot_standing
        paths = [write_json(Path(args.out) / "stand.json", m), plot_standing(result, Path(args.out) / "stand.png")]
        if not args.json:
            print("wrote " + ", ".join(str(p) for p in paths))
    _save_html(meshcat, args.html)
    if args.json:
        print(json.dumps(m))
    else:
        print(f"stand {m['dim']} springs={m['springs']} {m['duration_s']:.2f} s: fell={m['fell']} "
              f"pelvis drift {1e3 * m['max_pelvis_drift_m']:.3f} mm, foot slip {1e3 * m['max_foot_slip_m']:.3f} mm, "
              f"real-time factor {m['real_time_factor']:.2f}")
    if m["fell"]:
        print(f"error: the robot fell while standing (pelvis down to {m['min_pelvis_height_m']:.3f} m)", file=sys.stderr)
        return EXIT_FELL
    return 0


def _cmd_optimize(args) -> int:
    if args.starts < 1:
        raise CliError(f"--starts = {args.starts}: must be >= 1")
    config = _load(args.config)
    if args.cost is not None:
        config.optimization.cost = args.cost
    from biped_drake.gait import GaitFileError, _plain
    from biped_drake.design import optimize
    from biped_drake.design.engine import Engine, StepOptimizationError, load_warm_start, solution_gait

    warm = None
    if args.warm_start:
        try:
            warm = load_warm_start(args.warm_start)
        except GaitFileError as e:
            raise CliError(str(e)) from None
    engine = Engine(config)
    log = (lambda m: None) if args.json else (lambda m: print(m, file=sys.stderr, flush=True))
    try:
        if args.method == "paper":
            options = {"progress": not args.json, "free_rest_angles": args.rest_angles == "free"}
        else:
            options = {"seed": args.seed, "starts": args.starts, "warm_start": warm,
                       "free_rest_angles": args.rest_angles in (None, "free")}
        sol = optimize(config, method=args.method, solver=args.solver, spring_mode=args.springs, engine=engine,
                       log=log, **options)
    except StepOptimizationError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_INFEASIBLE
    gait = solution_gait(sol, engine)
    report = dict(gait.info["evaluation"])
    powered = gait.info["evaluation_powered"]
    if not powered["feasible"]:  # the same motion must also pass with the springs removed, all motors on
        report["feasible"] = False
        report["first_failing_check"] = report["first_failing_check"] or f"powered: {powered['first_failing_check']}"
    gait.info["feasible"] = bool(report["feasible"])
    stem = Path(args.out) / f"gait_{args.method}_{args.springs}"
    npz, _ = gait.save(stem)
    summary = {
        "method": args.method, "solver": gait.info["solver"], "J": report["J"], "J_phases": report["J_phases"],
        "J_optimizer": sol.J, "springs": gait.springs.as_summary(), "durations_s": gait.info["durations_s"],
        "durations_tried": gait.info["durations_tried"], "wall_time_s": gait.info["wall_time_s"],
        "gait_file": str(npz), "evaluation": report, "cost": gait.info.get("cost"),
        "step_energy": gait.info.get("step_energy"),
    }
    if args.json:
        print(json.dumps(_plain(summary)))
    else:
        e = report
        d = summary["durations_s"]
        print(f"{args.method} ({summary['solver']}): J = {summary['J']:.4f} N^2*m^2*s (evaluator; optimizer "
              f"{sol.J:.4f}), durations SSP/DSP1/DSP2 {d[0]:.2f}/{d[1]:.2f}/{d[2]:.2f} s, "
              f"{summary['wall_time_s']:.1f} s; wrote {npz}")
        print(f"  feasible {e['feasible']}: passive torque {100 * e['max_passive_torque_ratio']:.3f} % of peak, "
              f"clearance {1e3 * e['min_clearance_m']:.2f} mm, friction {e['max_friction_ratio']:.3f}, "
              f"ZMP margin {1e3 * e['min_zmp_margin_m']:.2f} mm (lift-off: {1e3 * e['liftoff_min_zmp_margin_m']:.1f} mm "
              f"for {1e3 * e['liftoff_zmp_outside_s']:.0f} ms), periodicity {e['periodicity_error']:.1e}")
        for label, ev in (("semi-active", e), ("powered", gait.info.get("evaluation_powered"))):
            if ev is not None:
                cop = ", ".join(f"{where} {1e3 * m:.2f}" for where, m in ev["min_cop_margin_by_foot_m"].items())
                print(f"  {label}: each foot's own CoP margin (mm, outside the lift-off window) {cop}; "
                      f"feasible {ev['feasible']}")
        k = gait.springs.stiffness
        print(f"  K ankle/knee/hip = {k['ankle_pitch']:.3f}/{k['knee']:.3f}/{k['hip_pitch']:.3f} N*m/rad")
        se = gait.info["step_energy"]
        semi, pw = se["semi-active"], se["powered"]
        print(f"  drive model ({semi['drive']}), one designed step: cost {gait.info['cost']}; semi-active J_tau "
              f"{semi['J_tau']:.4f} N^2*m^2*s, supply {semi['supply_J']:.3f} J (copper i^2 R {semi['copper_J']:.3f} J); "
              f"powered J_tau {pw['J_tau']:.4f}, supply {pw['supply_J']:.3f} J (copper {pw['copper_J']:.3f} J); "
              f"ratio {semi['supply_J'] / pw['supply_J']:.3f}")
    if not report["feasible"]:
        print(f"error: the evaluator rejects the gait: first failing check {report['first_failing_check']}; "
              f"saved as {npz}, marked infeasible", file=sys.stderr)
        return EXIT_INFEASIBLE
    return 0


def _load_gait(path):
    from biped_drake.gait import Gait, GaitFileError
    try:
        return Gait.load(path)
    except GaitFileError as e:
        raise CliError(str(e)) from None


def _gait(args):
    if args.steps < 1:
        raise CliError(f"--steps = {args.steps}: must be >= 1")
    return _load_gait(args.gait)


def _headline(m) -> str:
    return (f"{m['mode']}: {m['steps_completed']}/{m['steps']} steps, fell={m['fell']}, distance "
            f"{100 * m['distance_m']:.1f} cm, electrical {m['electrical_energy_J']:.2f} J, mechanical |P| "
            f"{m['mechanical_abs_energy_J']:.3f} J, C_et {m['C_et']:.2f}, ZMP inside {100 * m['zmp_inside_fraction']:.1f} % "
            f"(min margin {1e3 * m['min_zmp_margin_m']:.2f} mm), RTF {m['real_time_factor']:.2f}")


def _cmd_simulate(args) -> int:
    from biped_drake.gait import _plain
    from biped_drake.analysis.walk import run_walking

    config = _load(args.config)
    gait = _gait(args)
    meshcat = _meshcat(args)
    metrics, _, _ = run_walking(gait, config, mode=args.mode, dim=args.dim, steps=args.steps, meshcat=meshcat,
                                gait3d=_gait3d(args, gait, config))
    _save_html(meshcat, args.html)
    print(json.dumps(_plain(metrics)) if args.json else _headline(metrics))
    if metrics["fell"]:
        f = metrics["fall"]
        print(f"error: the robot fell in step {f['step']} ({f['phase']}) at t = {f['t']:.3f} s: {f['reason']}",
              file=sys.stderr)
        return EXIT_FELL
    return 0


def _cmd_compare(args) -> int:
    from biped_drake.gait import _plain
    from biped_drake.analysis.report import compare_modes

    config = _load(args.config)
    gait = _gait(args)
    result = compare_modes(gait, config, dim=args.dim, steps=args.steps, out=Path(args.out), gait3d=_gait3d(args, gait, config))
    if args.json:
        print(json.dumps(_plain(result["summary"])))
    else:
        for mode in ("semi_active", "powered"):
            print(_headline(result["summary"][mode]))
        for mode, r in result["summary"].get("gait3d_evaluation", {}).items():
            print(f"3D gait ({mode.replace('_', '-')}) at design level: feasible {r['feasible']}"
                  f"{'' if r['feasible'] else ' (' + r['first_failing_check'] + ')'}: friction {r['max_friction_ratio']:.3f}, "
                  f"ZMP margin {1e3 * r['min_zmp_margin_m']:.2f} mm, clearance {1e3 * r['min_clearance_m']:.2f} mm, "
                  f"periodicity {r['periodicity_error_rad']:.1e}")
        print(f"electrical energy ratio semi-active / powered = {result['summary']['electrical_ratio']:.3f}; "
              f"report: {result['report']}")
    fell = [m for m in ("semi_active", "powered") if result["summary"][m]["fell"]]
    for mode in fell:
        f = result["summary"][mode]["fall"]
        print(f"error: {mode} walking fell in step {f['step']} ({f['phase']}) at t = {f['t']:.3f} s: {f['reason']}",
              file=sys.stderr)
    return EXIT_FELL if fell else 0


def main(argv: list[str] | None = None) -> int:
    logging.getLogger("drake").setLevel(logging.ERROR)
    parser = build_parser()
    args = parser.parse_args(argv)
    from biped_drake.config import ConfigError
    from biped_drake.model.plant import ModelError
    from biped_drake.model.postures import PostureError
    from biped_drake.model.springs import SpringSizingError
    try:
        return args.run(args)
    except (ConfigError, ModelError, PostureError, SpringSizingError) as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except CliError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.code
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
