"""The commands of `biped-drake` (`cli.py` parses, these compose the stages; `stand` and `urdf` are
in `commands_robot.py`): each reads its inputs, checks them before any work, runs the stages and
prints; bad input is a `CliError`."""

from __future__ import annotations

import contextlib
import json
import math
import os
import sys
from pathlib import Path

from biped_drake.choices import MODE_KEYS, MODES, key_mode, mode_key

EXIT_BAD_INPUT = 2  # a malformed config, a wrong file, an out-of-range option, an unreachable posture or sway
EXIT_INFEASIBLE = 3  # no feasible step, or a gait the evaluator rejects
EXIT_FELL = 4  # the robot fell


class CliError(Exception):
    def __init__(self, message: str, code: int = EXIT_BAD_INPUT):
        super().__init__(message)
        self.code = code


def energy_command(args) -> int:
    """`biped-drake energy`: every reading's config checked first, then the energy study into --out."""
    from biped_drake.analysis.study import DEFAULT_READINGS, main_study

    if args.steps < 1:
        raise CliError(f"--steps = {args.steps}: must be >= 1")
    root = Path(__file__).resolve().parent.parent
    readings = args.readings or list(DEFAULT_READINGS)
    for r in readings:  # every config is read and checked before any work
        read_config(r if Path(r).is_absolute() or Path(r).exists() else root / r)
    out = writable_folder(args.out)
    return main_study(
        [r if Path(r).exists() else str(root / r) for r in readings], steps=args.steps, out=out, root=Path.cwd()
    )


def writable_folder(path) -> Path:
    """`path` as a folder that can be made and written, checked before any work without making it
    (a failed run leaves nothing behind); CliError if not."""
    out = Path(path)
    existing = out
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise CliError(f"--out {out}: cannot write there ({existing} is a file, not a folder)")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise CliError(f"--out {out}: cannot write there ({existing} is not writable)")
    return out


def sweep_command(args) -> int:
    """`biped-drake sweep`: the spec and --out checked first, then every grid point optimized and compared."""
    from biped_drake.analysis.sweep import SweepError, load_spec, points, run_sweep

    if args.workers is not None and args.workers < 1:
        raise CliError(f"--workers = {args.workers}: must be >= 1")
    try:
        spec = load_spec(args.spec)
        n = len(points(spec))  # every point's config resolved and checked before any work
    except SweepError as e:
        raise CliError(str(e)) from None
    out = writable_folder(args.out)
    log = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731
    log(f"{n} points; workers: {args.scheduler or f'a local cluster of {args.workers or os.cpu_count()}'}")
    result = run_sweep(spec, out, scheduler=args.scheduler, workers=args.workers, log=log)
    table = result["table"]
    shown = [
        c
        for c in ("point", *spec_fields(spec), "J", "ratio", "C_et_semi", "feasible", "fell", "error")
        if c in table.columns
    ]
    print(table[shown].to_string(index=False))
    return 0


def robustness_command(args) -> int:
    """`biped-drake robustness`: the Monte Carlo of walks on perturbed robots; the summary printed and written."""
    from biped_drake.analysis.robustness import run_robustness, summary_lines, write_robustness

    if args.samples < 1:
        raise CliError(f"--samples = {args.samples}: must be >= 1")
    if args.workers is not None and args.workers < 1:
        raise CliError(f"--workers = {args.workers}: must be >= 1")
    if args.perturb >= 1:
        raise CliError(f"--perturb = {args.perturb}: must be below 1 (a fraction of each design value)")
    push = None
    if args.push is not None:
        from biped_drake.sim.push import Push, PushError

        try:
            push = Push.parse(args.push, direction=args.push_direction, step=args.push_step)
        except PushError as e:
            raise CliError(str(e)) from None
        if push.direction in ("left", "right") and args.dim != "3d":
            raise CliError(f"--push-direction {push.direction}: a sideways push needs --dim 3d")
        if push.step >= args.steps:
            raise CliError(f"--push-step {push.step}: the walk has steps 0 to {args.steps - 1} (--steps {args.steps})")
    config = read_config(args.config)
    gait = _gait(args, config)
    gait3d = _gait3d(args, gait, config)
    out = writable_folder(args.out)
    modes = MODES if args.mode == "both" else (args.mode,)
    result = run_robustness(
        gait,
        config,
        samples=args.samples,
        fraction=args.perturb,
        seed=args.seed,
        dim=args.dim,
        modes=modes,
        steps=args.steps,
        gait3d=gait3d,
        workers=args.workers,
        push=push,
        sensor_noise=not args.no_sensor_noise,
    )
    paths = write_robustness(result, out)
    print("\n".join(summary_lines(result)))
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0


def spec_fields(spec) -> list[str]:
    return [field for fields in spec.axes.values() for field in fields]


def _infeasible_summary(args, error) -> dict:
    """`optimize --json` when no step is found: the reason, and the least-violating step's binding
    constraint, violation, J, springs and durations where the search kept one."""
    out = {"method": args.method, "springs_mode": args.springs, "feasible": False, "error": str(error)}
    best = error.best
    if best is not None:
        info = best.info or {}
        out["closest"] = {
            "binding_constraint": best.worst,
            "violation": best.violation,
            "J_optimizer": best.J,
            "springs": best.shooting.spring_set(best.x).as_summary(),
            "durations_s": list(best.shooting.durations),
            "durations_tried": info.get("durations_tried"),
            "wall_time_s": info.get("wall_time_s"),
        }
    return out


def _frontal_headline(g3, evaluation: dict, sway: float, npz) -> list[str]:
    """`frontal`'s printed lines: the sway and the frontal springs, the postures' rolls against
    Table II, each mode's 3D checks, and the passive swing's relaxation."""
    from biped_drake.design.frontal.swing import relaxation_summary

    k, rest, rolls = g3.springs.stiffness, g3.springs.rest_rad, g3.info["rolls_vs_table_ii"]
    lines = []
    lines.append(
        f"3D gait: sway {100 * sway:.1f} cm, frontal springs hip roll/ankle roll/hip yaw = "
        f"{k['hip_roll']:.3f}/{k['ankle_roll']:.3f}/{k['hip_yaw']:.3f} N*m/rad, rest "
        f"{math.degrees(rest['hip_roll']):.1f}/{math.degrees(rest['ankle_roll']):.1f}/{math.degrees(rest['hip_yaw']):.1f} deg "
        f"(left leg; {g3.info['frontal_springs']}), passive leg's frontal motors on: "
        f"{', '.join(g3.passive_powered()) or 'none'}, "
        f"int u^2 dt semi-active {g3.info['J']['semi-active']:.4f}, powered {g3.info['J']['powered']:.4f} N^2*m^2*s; wrote {npz}"
    )
    for posture, row in rolls.items():
        lines.append(
            f"  {posture}: "
            + ", ".join(
                f"{sym} {v['ours_deg']:.1f} deg (Table II {v['table_ii_deg']:.1f}, {v['difference_deg']:+.1f})"
                for sym, v in row.items()
            )
        )
    for mode, r in evaluation.items():
        lines.append(
            f"  {key_mode(mode)}: feasible {r.feasible}: friction {r.max_friction_ratio:.3f}, "
            f"ZMP margin {1e3 * r.min_zmp_margin_m:.2f} mm, clearance {1e3 * r.min_clearance_m:.2f} mm, "
            f"periodicity {r.periodicity_error_rad:.1e}, passive torque {100 * r.max_passive_torque_ratio:.2f} % of peak"
        )
    if g3.info.get("passive_swing"):
        lines.append("  " + relaxation_summary(g3.info["passive_swing"]))
    return lines


def frontal_command(args) -> int:
    """`biped-drake frontal`: the 3D gait of a sagittal Gait (sway, feedforward, frontal springs), checked and saved."""
    from biped_drake.design.checks.energy import gait3d_step_energy
    from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d
    from biped_drake.design.frontal.builder import (
        SWAY_AMPLITUDE_M,
        FrontalError,
        SwayUnreachable,
        build_gait_3d,
        optimize_sway,
        posture_rolls_vs_table_ii,
    )
    from biped_drake.gait import to_plain

    config = read_config(args.config)
    gait = _load_gait(args.gait, config)
    writable_folder(args.out)
    design = args.design or config.frontal.design
    sway = args.sway if args.sway is not None else SWAY_AMPLITUDE_M
    frontal_springs = args.frontal_springs or "optimized"
    passive_swing = args.passive_swing or "dynamics"
    kw = dict(
        swing_powered=gait.passive_motors(0),
        passive_powered=tuple(config.controller.passive_powered_3d),
        frontal_springs=frontal_springs,
        passive_swing=passive_swing,
    )
    tries = None
    x0 = None
    if design == "optimized":
        given = [
            f
            for f, v in (
                ("--sway", args.sway),
                ("--frontal-springs", args.frontal_springs),
                ("--passive-swing", args.passive_swing),
            )
            if v is not None
        ]
        if given:
            raise CliError(
                f"{given[0]} applies to --design sway; the optimized design makes the sway and the springs itself"
            )
        if args.warm_start:
            x0 = _frontal_warm_start(args.warm_start)
    elif args.warm_start:
        raise CliError("--warm-start applies to --design optimized")
    try:
        if design == "optimized":
            g3 = _designed_gait_3d(gait, config, x0)
            sway, frontal_springs, passive_swing = g3.sway_amplitude_m, "designed with the step", "dynamics"
        elif sway == "optimal":
            sway, g3, tries = optimize_sway(gait, config, progress=True, **kw)  # the bar is on stderr
        else:
            g3 = build_gait_3d(gait, config, amplitude_m=sway, progress=True, **kw)
    except SwayUnreachable as e:
        given = args.sway if args.sway is not None else sway
        raise CliError(f"--sway = {given}{'' if given == 'optimal' else ' m'}: {e}") from None
    except FrontalError as e:
        raise CliError(str(e), EXIT_INFEASIBLE) from None
    evaluation = {mode_key(m): evaluate_gait_3d(gait, g3, config, m) for m in MODES}
    if tries is not None:
        g3.info["sway_tries"] = [{"sway_m": a, "J": j, "passes": ok, "failing": why} for a, j, ok, why in tries]
    g3.info["rolls_vs_table_ii"] = rolls = posture_rolls_vs_table_ii(gait, g3, config)
    npz, _ = g3.save(Path(args.out) / "gait3d", gait, {m: r.to_json() for m, r in evaluation.items()})
    k, rest = g3.springs.stiffness, g3.springs.rest_rad
    energy = {mode_key(m): gait3d_step_energy(gait, g3, config, m) for m in MODES}
    summary = {
        "gait3d_file": str(npz),
        "design": design,
        "sway_amplitude_m": sway,
        "frontal_springs": frontal_springs,
        "springs_Nm_per_rad": {j: k[j] for j in ("hip_roll", "ankle_roll", "hip_yaw")},
        "spring_rest_angles_deg": {j: math.degrees(rest[j]) for j in ("hip_roll", "ankle_roll", "hip_yaw")},
        "passive_powered": list(g3.passive_powered()),
        "J": g3.info["J"],
        "J_without_frontal_springs": g3.info.get("J_without_frontal_springs"),
        "passive_swing": g3.info.get("passive_swing", passive_swing),
        "rolls_vs_table_ii": rolls,
        "evaluation": {m: r.to_json() for m, r in evaluation.items()},
        "motors_on_per_phase": g3.motors_on_per_phase(gait),
        "design_energy": {m: e.to_json() for m, e in energy.items()},
    }
    if design == "optimized":
        summary["frontal_design"] = {
            k: g3.info[k] for k in ("design_J_phases", "solver", "solver_result", "evaluations", "wall_s", "compile_s")
        }
    if tries is not None:
        summary["sway_tries"] = g3.info["sway_tries"]
    if args.json:
        print(json.dumps(to_plain(summary)))
    else:
        print("\n".join(_frontal_headline(g3, evaluation, sway, npz)))
        print(
            f"  motors on per phase (semi-active, SSP/DSP1/DSP2): {'/'.join(map(str, summary['motors_on_per_phase'].values()))}"
        )
        for e in energy.values():
            print("\n".join("  " + line for line in e.lines()))
    failing = [m for m, r in evaluation.items() if not r.feasible]
    for mode in failing:
        print(
            f"error: the 3D gait fails the evaluator in {key_mode(mode)} mode: "
            f"{evaluation[mode].first_failing_check}; saved as {npz}, marked infeasible",
            file=sys.stderr,
        )
    return EXIT_INFEASIBLE if failing else 0


def _designed_gait_3d(gait, config, x0=None):
    """The Gait3D of the frontal design (`design.frontal.optimize3d`) from x0 (default its own
    start), its bar on stderr; FrontalError when it finds no step, CliError when x0 does not fit."""
    from biped_drake.design.frontal.optimize3d import FrontalStartError, design_frontal, frontal_gait_3d
    from biped_drake.progress import between_bars

    say = between_bars(lambda line: print(line, file=sys.stderr))
    try:
        fs, design = design_frontal(gait, config, x0=x0, progress=True, log=say)
    except FrontalStartError as e:
        raise CliError(f"--warm-start: {e}") from None
    return frontal_gait_3d(fs, design)


def _frontal_warm_start(path):
    """The `parameters` list of a YAML file (the frontal design's start), as floats."""
    import yaml

    try:
        record = yaml.safe_load(Path(path).read_text())
        values = [float(v) for v in record["parameters"]]
    except OSError as e:
        raise CliError(f"--warm-start {path}: cannot read it ({e.strerror})") from None
    except (yaml.YAMLError, TypeError, KeyError, ValueError):
        raise CliError(f"--warm-start {path}: not a YAML file with a list of numbers under 'parameters'") from None
    return values


def _gait3d(args, gait, config):
    """With --dim 3d: the 3D gait file named by --gait3d (checked against the Gait), else the Gait3D
    made from the Gait as `frontal.design` says (designed, or built at the default sway); None in
    the sagittal plane."""
    if not getattr(args, "gait3d", None):
        if getattr(args, "dim", "sagittal") != "3d":
            return None
        from biped_drake.design.frontal.builder import FrontalError, walking_gait_3d

        optimized = config.frontal.design == "optimized"
        try:
            return _designed_gait_3d(gait, config) if optimized else walking_gait_3d(gait, config)
        except FrontalError as e:
            code = EXIT_INFEASIBLE if optimized else EXIT_BAD_INPUT
            raise CliError(f"--dim 3d: the Gait's 3D gait cannot be built: {e}", code) from None
    if args.dim != "3d":
        raise CliError("--gait3d needs --dim 3d")
    from biped_drake.gait import GaitFileError
    from biped_drake.gait3d import Gait3D

    try:
        return Gait3D.load(args.gait3d, gait)
    except GaitFileError as e:
        raise CliError(str(e)) from None


def read_config(path):
    """The config at `path` (`config.load_config`, imported when first called)."""
    from biped_drake.config import load_config

    return load_config(path)


def start_meshcat(args):
    """A started Meshcat when --meshcat or --html asks for one (its address on stderr), else None."""
    if not (getattr(args, "meshcat", False) or getattr(args, "html", None)):
        return None
    from pydrake.geometry import StartMeshcat

    meshcat = StartMeshcat()
    print(f"Meshcat: {meshcat.web_url()}", file=sys.stderr)
    return meshcat


def save_replay_html(meshcat, path, path_xyz):
    """The standalone recording on `meshcat`, the camera aimed along `path_xyz` (the pelvis), to `path`."""
    if meshcat is not None and path:
        from biped_drake.analysis.replay import recording_html
        from biped_drake.io import write_atomic

        write_atomic(path, recording_html(meshcat, path_xyz))
        print(f"wrote {path}", file=sys.stderr)


def _optimize_headline(summary: dict, gait, npz) -> list[str]:
    """`optimize`'s printed lines: J and the durations, the evaluator's checks, each foot's CoP
    margin in both modes, the spring constants and the designed step through the drive model."""
    lines = []
    e = summary["evaluation"]
    d = summary["durations_s"]
    lines.append(
        f"{summary['method']} ({summary['solver']}): J = {summary['J']:.4f} N^2*m^2*s (evaluator; optimizer "
        f"{summary['J_optimizer']:.4f}), durations SSP/DSP1/DSP2 {d[0]:.2f}/{d[1]:.2f}/{d[2]:.2f} s, "
        f"{summary['wall_time_s']:.1f} s; wrote {npz}"
    )
    lines.append(
        f"  feasible {e['feasible']}: passive torque {100 * e['max_passive_torque_ratio']:.3f} % of peak, "
        f"clearance {1e3 * e['min_clearance_m']:.2f} mm, friction {e['max_friction_ratio']:.3f}, "
        f"ZMP margin {1e3 * e['min_zmp_margin_m']:.2f} mm (lift-off: {1e3 * e['liftoff_min_zmp_margin_m']:.1f} mm "
        f"for {1e3 * e['liftoff_zmp_outside_s']:.0f} ms), periodicity {e['periodicity_error']:.1e}"
    )
    for label, ev in (("semi-active", e), ("powered", gait.info.get("evaluation_powered"))):
        if ev is not None:
            cop = ", ".join(f"{where} {1e3 * m:.2f}" for where, m in ev["min_cop_margin_by_foot_m"].items())
            lines.append(
                f"  {label}: each foot's own CoP margin (mm, outside the lift-off window) {cop}; "
                f"feasible {ev['feasible']}"
            )
    k = gait.springs.stiffness
    lines.append(f"  K ankle/knee/hip = {k['ankle_pitch']:.3f}/{k['knee']:.3f}/{k['hip_pitch']:.3f} N*m/rad")
    se = gait.info["step_energy"]
    semi, pw = se["semi-active"], se["powered"]
    lines.append(
        f"  drive model ({semi['drive']}), one designed step: cost {gait.info['cost']}; semi-active J_tau "
        f"{semi['J_tau']:.4f} N^2*m^2*s, supply {semi['supply_J']:.3f} J (copper i^2 R {semi['copper_J']:.3f} J); "
        f"powered J_tau {pw['J_tau']:.4f}, supply {pw['supply_J']:.3f} J (copper {pw['copper_J']:.3f} J); "
        f"ratio {semi['supply_J'] / pw['supply_J']:.3f}"
    )
    return lines


def optimize_command(args) -> int:
    """`biped-drake optimize`: the options checked first, then the optimal step solved, evaluated and saved."""
    if args.starts < 1:
        raise CliError(f"--starts = {args.starts}: must be >= 1")
    if args.workers is not None and args.workers < 1:
        raise CliError(f"--workers = {args.workers}: must be >= 1")
    if args.method != "paper" and (args.workers is not None or args.scheduler):
        raise CliError("--workers and --scheduler are for --method paper (its K grid)")
    config = read_config(args.config)
    for field in ("cost", "gradients", "row_screening", "variable_scaling"):  # flags named as the fields
        if getattr(args, field) is not None:
            setattr(config.optimization, field, getattr(args, field))
    if args.method == "paper" and config.optimization.swing == "powered":
        raise CliError("--method paper: optimization.swing: powered is solved by --method simultaneous")
    from biped_drake.design import optimize
    from biped_drake.design.optimizer.solution import solution_gait
    from biped_drake.design.optimizer.step_models import StepModels, StepOptimizationError
    from biped_drake.design.optimizer.warm_start import load_warm_start
    from biped_drake.gait import GaitFileError, to_plain

    warm = None
    if args.warm_start:
        try:
            warm = load_warm_start(args.warm_start)
        except GaitFileError as e:
            raise CliError(str(e)) from None
    writable_folder(args.out)
    models = StepModels(config)
    log = (lambda m: None) if args.json else (lambda m: print(m, file=sys.stderr, flush=True))
    grid_on_dask = args.method == "paper" and (args.scheduler or args.workers != 1)
    stack = contextlib.ExitStack()  # the Dask cluster of the paper's K grid, closed once the search ends
    try:
        if args.method == "paper":
            options = {"progress": True, "free_rest_angles": args.rest_angles == "free"}  # the bar is on stderr
            if grid_on_dask:
                from biped_drake.analysis.sweep import dask_client

                options["client"] = stack.enter_context(dask_client(args.scheduler, args.workers))
        else:
            options = {
                "seed": args.seed,
                "starts": args.starts,
                "warm_start": warm,
                "free_rest_angles": args.rest_angles in (None, "free"),
            }
        sol = optimize(
            config, method=args.method, solver=args.solver, spring_mode=args.springs, models=models, log=log, **options
        )
    except StepOptimizationError as e:
        print(f"error: {e}", file=sys.stderr)
        if args.json:  # the closest step the search found, for a script to read
            print(json.dumps(to_plain(_infeasible_summary(args, e))))
        return EXIT_INFEASIBLE
    finally:
        stack.close()
    gait = solution_gait(sol, models)
    report = dict(gait.info["evaluation"])
    powered = gait.info["evaluation_powered"]
    if not powered["feasible"]:  # the same motion must also pass with the springs removed, all motors on
        report["feasible"] = False
        report["first_failing_check"] = report["first_failing_check"] or f"powered: {powered['first_failing_check']}"
    gait.info["feasible"] = bool(report["feasible"])
    stem = Path(args.out) / f"gait_{args.method}_{args.springs}"
    npz, _ = gait.save(stem)
    summary = {
        "method": args.method,
        "solver": gait.info["solver"],
        "J": report["J"],
        "J_phases": report["J_phases"],
        "J_optimizer": sol.J,
        "springs": gait.springs.as_summary(),
        "durations_s": gait.info["durations_s"],
        "durations_tried": gait.info["durations_tried"],
        "wall_time_s": gait.info["wall_time_s"],
        "gait_file": str(npz),
        "evaluation": report,
        "cost": gait.info.get("cost"),
        "step_energy": gait.info.get("step_energy"),
    }
    if args.json:
        print(json.dumps(to_plain(summary)))
    else:
        print("\n".join(_optimize_headline(summary, gait, npz)))
    if not report["feasible"]:
        print(
            f"error: the evaluator rejects the gait: first failing check {report['first_failing_check']}; "
            f"saved as {npz}, marked infeasible",
            file=sys.stderr,
        )
        return EXIT_INFEASIBLE
    return 0


def _load_gait(path, config=None):
    """The Gait file `path`; with `config`, refused unless designed on the config's robot."""
    from biped_drake.gait import Gait, GaitFileError

    try:
        gait = Gait.load(path)
        if config is not None:
            gait.check_robot(config, path)
    except GaitFileError as e:
        raise CliError(str(e)) from None
    return gait


def _gait(args, config=None):
    if args.steps < 1:
        raise CliError(f"--steps = {args.steps}: must be >= 1")
    return _load_gait(args.gait, config)


def _headline(walk) -> str:
    m, run = walk.metrics, walk.run
    return (
        f"{run.mode}: {run.steps_completed}/{run.steps} steps, fell={run.fell}, distance "
        f"{100 * m.distance_m:.1f} cm, electrical {m.electrical_energy_J:.2f} J, mechanical |P| "
        f"{m.mechanical_abs_energy_J:.3f} J, C_et {m.C_et:.2f}, ZMP inside {100 * m.zmp_inside_fraction:.1f} % "
        f"(min margin {1e3 * m.min_zmp_margin_m:.2f} mm), RTF {run.real_time_factor:.2f}"
    )


def simulate_command(args) -> int:
    """`biped-drake simulate`: one walk of a Gait; its headline (or JSON) printed; EXIT_FELL if it falls."""
    from biped_drake.analysis.walk import run_walking, walk_duration_s
    from biped_drake.gait import to_plain
    from biped_drake.progress import simulated_time_bar

    config = read_config(args.config)
    gait = _gait(args, config)
    gait3d = _gait3d(args, gait, config)
    meshcat = start_meshcat(args)

    with simulated_time_bar([walk_duration_s(gait, config, args.steps)], f"simulate {args.mode} {args.dim}"):
        walk = run_walking(gait, config, mode=args.mode, dim=args.dim, steps=args.steps, meshcat=meshcat, gait3d=gait3d)
    save_replay_html(meshcat, args.html, walk.log.pelvis)
    print(json.dumps(to_plain(walk.to_json())) if args.json else _headline(walk))
    if walk.run.fell:
        f = walk.run.fall
        print(
            f"error: the robot fell in step {f.step} ({f.phase}) at t = {f.t:.3f} s: {f.reason}",
            file=sys.stderr,
        )
        return EXIT_FELL
    return 0


def compare_command(args) -> int:
    """`biped-drake compare`: the same walk semi-active and powered, the report written into --out."""
    from biped_drake.analysis.report import compare_modes, summary_json
    from biped_drake.gait import to_plain

    config = read_config(args.config)
    gait = _gait(args, config)
    writable_folder(args.out)
    result = compare_modes(
        gait,
        config,
        dim=args.dim,
        steps=args.steps,
        out=Path(args.out),
        gait3d=_gait3d(args, gait, config),
        replay=args.html,
    )
    if args.json:
        print(json.dumps(to_plain(summary_json(result["summary"]))))
    else:
        for mode in MODE_KEYS:
            print(_headline(result["summary"][mode]))
        for mode, r in result["summary"].get("gait3d_evaluation", {}).items():
            print(
                f"3D gait ({key_mode(mode)}) at design level: feasible {r['feasible']}"
                f"{'' if r['feasible'] else ' (' + r['first_failing_check'] + ')'}: friction {r['max_friction_ratio']:.3f}, "
                f"ZMP margin {1e3 * r['min_zmp_margin_m']:.2f} mm, clearance {1e3 * r['min_clearance_m']:.2f} mm, "
                f"periodicity {r['periodicity_error_rad']:.1e}"
            )
        print(
            f"electrical energy ratio semi-active / powered = {result['summary']['electrical_ratio']:.3f}; "
            f"report: {result['report']}"
        )
    fell = [m for m in MODE_KEYS if result["summary"][m].run.fell]
    for mode in fell:
        f = result["summary"][mode].run.fall
        print(
            f"error: {mode} walking fell in step {f.step} ({f.phase}) at t = {f.t:.3f} s: {f.reason}",
            file=sys.stderr,
        )
    return EXIT_FELL if fell else 0
