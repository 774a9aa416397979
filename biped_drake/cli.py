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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="biped-drake",
        description="Design, optimize, simulate and evaluate the semi-active biped on Drake.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    stand = sub.add_parser("stand", help="hold posture 1 under PD + gravity feedforward and report drift and slip",
                           description="Simulate the biped standing in posture 1 (both feet flat, l_step apart) "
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

    opt = sub.add_parser("optimize", help="optimal gait and spring constants for one step (work in progress)",
                         description="Solve one semi-active step and its spring constants (section IV) with the "
                                     "simultaneous collocation, check it with the independent evaluator at 10x "
                                     "resampling, and save the Gait (.npz + .yaml). Exit 3 when the gait is not "
                                     "feasible (it is still saved, marked infeasible). The paper's sequential "
                                     "method is not built yet.")
    opt.add_argument("--config", default=None, help="YAML config (default: configs/paper.yaml)")
    opt.add_argument("--method", choices=("collocation",), default="collocation", help="optimizer (default collocation)")
    opt.add_argument("--solver", choices=("snopt", "ipopt"), default=None, help="NLP solver (default: optimization.solver)")
    opt.add_argument("--springs", choices=("linear", "composite"), default="linear", help="spring model (default linear)")
    opt.add_argument("--seed", type=int, default=0, help="seed of the multi-start noise (default 0)")
    opt.add_argument("--starts", type=int, default=1, help="number of starts (default 1)")
    opt.add_argument("--free-rest-angles", action="store_true", help="rest angles of the pitch springs as decision variables")
    opt.add_argument("--out", default="results", help="folder for the gait files (default results)")
    opt.add_argument("--json", action="store_true", help="print the result as one JSON object")
    opt.set_defaults(run=_cmd_optimize)
    return parser


def _load(path):
    from .config import load_config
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
        from .io import write_atomic
        write_atomic(path, meshcat.StaticHtml())
        print(f"wrote {path}", file=sys.stderr)


def _cmd_stand(args) -> int:
    from .standing import run_standing
    from .io import write_json

    config = _load(args.config)
    meshcat = _meshcat(args)
    result = run_standing(config, dim=args.dim, springs=args.springs, duration_s=args.duration, meshcat=meshcat)
    m = result.metrics
    if args.out:
        from .plots import plot_standing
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
    import math as _math

    from .evaluate import evaluate_gait, public
    from .gait import _plain
    from .optimize import optimize_collocation

    if args.starts < 1:
        raise CliError(f"--starts = {args.starts}: must be >= 1")
    config = _load(args.config)
    gait = optimize_collocation(config, solver=args.solver, spring_mode=args.springs, seed=args.seed,
                                starts=args.starts, free_rest_angles=args.free_rest_angles)
    report = public(evaluate_gait(gait, config))
    gait.info["evaluation"] = report
    gait.info["feasible"] = bool(report["feasible"])
    stem = Path(args.out) / f"gait_{args.method}_{args.springs}"
    npz, _ = gait.save(stem)
    s = gait.springs
    summary = {
        "method": args.method, "solver": gait.info["solver"], "J": report["J"], "J_phases": report["J_phases"],
        "J_optimizer": gait.info["J_optimizer"], "solver_success": gait.info["solver_success"],
        "springs": s.as_summary(), "durations_s": gait.info["durations_s"],
        "wall_time_s": gait.info["wall_time_s"], "gait_file": str(npz),
        "evaluation": {k: report[k] for k in (
            "feasible", "first_failing_check", "max_passive_torque_Nm", "max_passive_torque_ratio", "min_clearance_m",
            "max_friction_ratio", "min_zmp_margin_m", "max_continuity_error", "max_posture_speed", "periodicity_error")},
    }
    if args.json:
        print(json.dumps(_plain(summary)))
    else:
        e = summary["evaluation"]
        print(f"{args.method} ({summary['solver']}): J = {summary['J']:.4f} N^2*m^2*s (evaluator), "
              f"solver success {summary['solver_success']}, {summary['wall_time_s']:.1f} s; wrote {npz}")
        print(f"  feasible {e['feasible']}: passive torque {100 * e['max_passive_torque_ratio']:.2f} % of peak, "
              f"clearance {1e3 * e['min_clearance_m']:.2f} mm, friction {e['max_friction_ratio']:.3f}, "
              f"ZMP margin {1e3 * e['min_zmp_margin_m']:.2f} mm")
    if not report["feasible"]:
        value = report.get({"passive_torque": "max_passive_torque_ratio", "clearance": "min_clearance_m",
                            "friction": "max_friction_ratio", "normal_force": "min_normal_force_N",
                            "zmp": "min_zmp_margin_m", "continuity": "max_continuity_error",
                            "posture_speed": "max_posture_speed", "periodicity": "periodicity_error"}
                           [report["first_failing_check"]])
        shown = f"{value:.4g}" if isinstance(value, float) and _math.isfinite(value) else str(value)
        print(f"error: no feasible gait: the evaluator's first failing check is {report['first_failing_check']} "
              f"({shown}); the best result is saved as {npz}, marked infeasible", file=sys.stderr)
        return EXIT_INFEASIBLE
    return 0


def main(argv: list[str] | None = None) -> int:
    logging.getLogger("drake").setLevel(logging.ERROR)
    parser = build_parser()
    args = parser.parse_args(argv)
    from .config import ConfigError
    from .model import ModelError
    from .postures import PostureError
    from .springs import SpringSizingError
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
