"""Command-line interface: `biped-drake COMMAND --help` (also `python -m biped_drake`).

Exit codes: 0 success; 2 bad input (config, arguments, unreachable posture); 3 no feasible
result (a failed solve); 4 the robot fell.
"""

from __future__ import annotations

import argparse
import logging
import math
import sys

from biped_drake.choices import (
    COMMAND_LINE_COSTS,
    DIMS,
    FRONTAL_DESIGNS,
    FRONTAL_SPRING_CHOICES,
    GRADIENTS,
    METHODS,
    MODES,
    PASSIVE_SWING_CHOICES,
    PUSH_DIRECTIONS,
    REST_ANGLE_CHOICES,
    ROW_SCREENINGS,
    SOLVERS,
    SPRING_MODES,
    SPRUNG_MODES,
    VARIABLE_SCALINGS,
)
from biped_drake.commands import (
    EXIT_BAD_INPUT,
    CliError,
    compare_command,
    energy_command,
    frontal_command,
    optimize_command,
    robustness_command,
    simulate_command,
    sweep_command,
)
from biped_drake.commands_robot import stand_command, urdf_command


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


class _Parser(argparse.ArgumentParser):
    """argparse with bad arguments in one line (`error: biped-drake CMD: ...`, exit 2), no usage dump."""

    def error(self, message: str):
        self.exit(EXIT_BAD_INPUT, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


def _flag(*names: str, **options) -> tuple[tuple[str, ...], dict]:
    """One option of a command: the names and keywords of its `add_argument`."""
    return names, options


def _json(what: str) -> tuple[tuple[str, ...], dict]:
    return _flag("--json", action="store_true", help=f"print the {what} as one JSON object")


# the options several commands share, each spelled once
CONFIG = _flag("--config", default=None, help="YAML config (default: configs/paper.yaml)")
GAIT = _flag("--gait", required=True, help="Gait file (.npz or .yaml) from `biped-drake optimize`")
MESHCAT = _flag("--meshcat", action="store_true", help="show the run in Meshcat (localhost)")
HTML_FILE = _flag("--html", default=None, help="write a standalone Meshcat recording to this file")


def _command(sub, name: str, run, flags, **texts) -> argparse.ArgumentParser:
    """The command `name`: its help and description (`texts`), its options in the order given,
    and `run`, what it calls with the parsed arguments."""
    parser = sub.add_parser(name, **texts)
    for names, options in flags:
        parser.add_argument(*names, **options)
    parser.set_defaults(run=run)
    return parser


# the options of simulate and compare, the two walks of a Gait
WALK_OPTIONS = [
    CONFIG,
    GAIT,
    _flag(
        "--dim",
        choices=DIMS,
        default="sagittal",
        help="model dimension (default sagittal; 3d: the 12-DOF robot with lateral sway, the passive "
        "leg's motors off but those of controller.passive_powered_3d)",
    ),
    _flag("--steps", type=int, default=10, help="number of steps (default 10)"),
    _flag(
        "--gait3d",
        default=None,
        help="3D gait file from `biped-drake frontal` (with --dim 3d; default: built from --gait)",
    ),
    _json("metrics"),
]


def _add_stand(sub) -> None:
    """`stand`: posture 1 held under PD and gravity feedforward."""
    _command(
        sub,
        "stand",
        stand_command,
        [
            CONFIG,
            _flag("--dim", choices=DIMS, default="3d", help="model dimension (default 3d)"),
            _flag(
                "--springs",
                choices=SPRING_MODES,
                default=None,
                help="spring model (default: the config's springs.mode)",
            ),
            _flag("--duration", type=_positive_float, default=3.0, help="simulated time, s (default 3)"),
            _flag("--out", default=None, help="folder for stand.json and stand.png (written atomically)"),
            _json("metrics"),
            MESHCAT,
            HTML_FILE,
        ],
        help="hold posture 1 under PD + gravity feedforward and report drift and slip",
        description="Simulate the biped standing in posture 1 (both feet flat, l_step / 2 apart) "
        "under PD + static feedforward, and report fall, drift, slip and speed.",
    )


def _add_urdf(sub) -> None:
    """`urdf`: the URDF made from a config."""
    _command(
        sub,
        "urdf",
        urdf_command,
        [CONFIG, _flag("--out", required=True, help="the URDF file to write")],
        help="write the robot's URDF, made from the config",
        description="Write the URDF the config makes (biped_drake/model/urdf.py: Table I's links, masses and "
        "COMs, the links' inertia boxes, the joint limits, the motors' effort and velocity limits, the feet), "
        "which every command's plant is parsed from, after Drake has parsed it into a plant; atomic. From "
        "configs/paper.yaml it is urdf/semi_active_biped.urdf.",
    )


def _add_optimize(sub) -> None:
    """`optimize`: the optimal step and spring constants."""
    _command(
        sub,
        "optimize",
        optimize_command,
        [
            CONFIG,
            _flag("--method", choices=METHODS, default="simultaneous", help="optimizer (default simultaneous)"),
            _flag("--solver", choices=SOLVERS, default=None, help="NLP solver (default: optimization.solver)"),
            _flag("--springs", choices=SPRUNG_MODES, default="linear", help="spring model (default linear)"),
            _flag("--seed", type=int, default=0, help="seed of the multi-start noise (default 0)"),
            _flag("--starts", type=int, default=1, help="number of starts (default 1)"),
            _flag(
                "--rest-angles",
                choices=REST_ANGLE_CHOICES,
                default=None,
                help="spring rest angles: decision variables or section V's rule (default: free for "
                "simultaneous, rule for paper, as the paper writes it)",
            ),
            _flag(
                "--warm-start",
                default=None,
                help="a Gait .npz (or a warm-start .yaml, e.g. configs/warm_starts/paper_linear.yaml) whose "
                "parameters and durations start the solve",
            ),
            _flag(
                "--cost",
                choices=COMMAND_LINE_COSTS,
                default=None,
                help="objective: the paper's integral of |tau_a|^2, or the step's supply energy through the "
                "motor drive model (default: optimization.cost)",
            ),
            _flag(
                "--gradients",
                choices=GRADIENTS,
                default=None,
                help="derivatives for the solver: forward differences of the batched model, or exact ones by "
                "forward-mode AD (JAX; compiles once per step grid, slower per gradient; default: "
                "optimization.gradients)",
            ),
            _flag(
                "--row-screening",
                choices=ROW_SCREENINGS,
                default=None,
                help="constraint rows the solver sees: every one, or only those near their bounds, the rest "
                "checked at each answer (default: optimization.row_screening)",
            ),
            _flag(
                "--variable-scaling",
                choices=VARIABLE_SCALINGS,
                default=None,
                help="the solver's variables as they are, or scaled by the cost's Gauss-Newton curvature at "
                "each solve's start (default: optimization.variable_scaling)",
            ),
            _flag(
                "--workers",
                type=int,
                default=None,
                help="paper: the K grid's points on a Dask LocalCluster of this many single-threaded worker "
                "processes (default: one per core); 1: one after another in this process, no Dask",
            ),
            _flag(
                "--scheduler",
                default=None,
                help="paper: a Dask scheduler address whose workers solve the K grid's points",
            ),
            _flag("--out", default="results", help="folder for the gait files (default results)"),
            _json("result"),
        ],
        help="optimal step and spring constants (section IV), checked by the evaluator",
        description="Solve one semi-active step and its spring constants (section IV), check it with "
        "the independent evaluator (the plant's dynamics at 10x resampling), and save the "
        "Gait (.npz + .yaml, atomic). Methods: simultaneous (every phase, K and the rest "
        "angles in one program, ZMP enforced; default), paper (section IV's K grid and "
        "phase-by-phase solve). Exit 3 when no feasible step is found.",
    )


def _add_simulate(sub) -> None:
    """`simulate`: one walk of a Gait."""
    simulate = "walk a Gait for N steps in simulation and measure energy, CoT and ZMP"
    _command(
        sub,
        "simulate",
        simulate_command,
        WALK_OPTIONS
        + [
            _flag(
                "--mode",
                choices=MODES,
                default="semi-active",
                help="semi-active (springs, passive leg off) or powered (no springs, all motors on)",
            ),
            MESHCAT,
            HTML_FILE,
        ],
        help=simulate,
        description=simulate + ". Exit 4 if the robot falls.",
    )


def _add_compare(sub) -> None:
    """`compare`: a Gait walked semi-active and powered, and the report."""
    compare = "walk a Gait semi-active and powered, and write the report (Fig. 6, Table III)"
    _command(
        sub,
        "compare",
        compare_command,
        WALK_OPTIONS
        + [
            _flag("--out", required=True, help="folder for report.md, report.html, PNGs and metrics.json"),
            _flag(
                "--html",
                action="store_true",
                help="also record each walk in Meshcat (the robot and its foot contact forces) and write the "
                "standalone pages replay_semi_active.html and replay_powered.html into --out, embedded in report.html",
            ),
        ],
        help=compare,
        description=compare + ". Exit 4 if the robot falls.",
    )


def _add_frontal(sub) -> None:
    """`frontal`: the 3D gait of a sagittal Gait."""
    _command(
        sub,
        "frontal",
        frontal_command,
        [
            CONFIG,
            GAIT,
            _flag(
                "--design",
                choices=FRONTAL_DESIGNS,
                default=None,
                help="the frontal plane: optimized as the sagittal step is (footnote 1: the rolls, the passive swing "
                "and the frontal springs one program; design.frontal.optimize3d), or the sway builder (IK on a "
                "lateral sway, springs fitted after); default the config's frontal.design",
            ),
            _flag(
                "--warm-start",
                default=None,
                help="--design optimized: start from the parameters in this YAML file (`parameters:`, as "
                "configs/warm_starts/frontal_paper.yaml or a gait3d.yaml `frontal` wrote); default the design's own start",
            ),
            _flag(
                "--sway",
                type=_sway,
                default=None,
                help="--design sway: pelvis sway over the stance foot, m (default 0.04, design.frontal.builder.SWAY_AMPLITUDE_M), or 'optimal': the least-effort "
                "sway in [0.02, 0.06] m that passes the 3D evaluator with the configured ZMP margin",
            ),
            _flag(
                "--frontal-springs",
                choices=FRONTAL_SPRING_CHOICES,
                default=None,
                help="--design sway: roll and yaw springs: their stiffness from springs.frontal_stiffness_grid_Nm_per_rad and rest "
                "angles designed on the 3D motion (optimized, the default), the rest angles alone at the config's "
                "stiffness (designed), or the config's",
            ),
            _flag(
                "--passive-swing",
                choices=PASSIVE_SWING_CHOICES,
                default=None,
                help="--design sway: the swing leg's unpowered joints in SSP: relaxed onto their springs and the dynamics, the "
                "passive leg's frontal springs designed with them (dynamics, the default; design.frontal.swing), or "
                "the IK path (kinematics)",
            ),
            _flag("--out", default="results", help="folder for gait3d.npz / gait3d.yaml (default results)"),
            _json("summary"),
        ],
        help="the 3D gait of a Gait: the frontal plane designed, 3D feedforward, frontal springs, checked",
        description="Make the 3D gait of a sagittal Gait: by default the frontal plane optimized as "
        "footnote 1 says (the active leg's rolls as polynomials per phase, the passive swing on its "
        "springs, the frontal springs, each loaded foot's wrench one a flat foot can make, exact "
        "gradients); with --design sway, a lateral sway over the stance foot, the pose by IK, the "
        "springs fitted after. Check it with the 3D evaluator (friction, ZMP, clearance, "
        "periodicity), print its energy per joint and mode (the designed step, through the drive "
        "model) and save it (.npz + .yaml, atomic). Exit 3 if the design finds no step or a mode "
        "fails the evaluator (the file is then still written, marked).",
    )


def _add_energy(sub) -> None:
    """`energy`: the energy study over reading configs."""
    _command(
        sub,
        "energy",
        energy_command,
        [
            _flag(
                "--readings",
                nargs="+",
                default=None,
                help="reading configs (default: configs/paper.yaml and every configs/readings/*.yaml but "
                "ankles_8cm_apart, which has no step at the paper's timing)",
            ),
            _flag("--steps", type=int, default=10, help="steps per walk (default 10)"),
            _flag("--out", default="results/energy", help="output folder (default results/energy)"),
        ],
        help="the energy study: readings (damping, drive type) x powered baselines",
        description="For each reading config: the optimal step, then the walk semi-active and "
        "powered (baselines a: the Gait's feedforward, c: open-chain feedforward), "
        "sagittal. Prints the table (energy per step, ratio, C_et, |mechanical| ratio) "
        "and writes energy.md, energy.json and a per-joint, per-cause attribution "
        "figure per reading.",
    )


def _add_sweep(sub) -> None:
    """`sweep`: a design-space study on Dask."""
    _command(
        sub,
        "sweep",
        sweep_command,
        [
            _flag("spec", help="sweep spec YAML (base, axes, combine, stages, steps)"),
            _flag("--out", required=True, help="output folder (resumable: a rerun skips finished points)"),
            _flag("--scheduler", default=None, help="address of a running dask scheduler (default: a LocalCluster)"),
            _flag("--workers", type=int, default=None, help="LocalCluster worker processes (default: one per core)"),
        ],
        help="a design-space study on Dask: config fields on a grid, each point optimize -> compare",
        description="Run a sweep spec (biped_drake/analysis/sweep.py; studies/*.yaml) on a Dask LocalCluster or "
        "an existing scheduler. Every point is validated before any work; finished points are skipped on a "
        "rerun; a failing point is a row with its error. Writes DIR/sweep.parquet, sweep.csv, sweep.png and "
        "DIR/points/<hash>/.",
    )


def _add_robustness(sub) -> None:
    """`robustness`: a Monte Carlo under model error."""
    _command(
        sub,
        "robustness",
        robustness_command,
        [
            CONFIG,
            GAIT,
            _flag("--dim", choices=DIMS, default="sagittal", help="model dimension (default sagittal)"),
            _flag("--gait3d", default=None, help="3D gait file from `biped-drake frontal` (with --dim 3d)"),
            _flag("--mode", choices=(*MODES, "both"), default="both", help="modes (default both)"),
            _flag("--samples", type=int, default=20, help="number of samples (default 20)"),
            _flag("--perturb", type=_positive_float, default=0.1, help="model error fraction (default 0.1: +-10 %%)"),
            _flag("--seed", type=int, default=0, help="seed (default 0)"),
            _flag("--steps", type=int, default=20, help="steps per walk (default 20)"),
            _flag("--workers", type=int, default=None, help="processes (default: one per core)"),
            _flag(
                "--push",
                default=None,
                help="a push in every sample: IMPULSE@PHASE, N*s and ssp|dsp1|dsp2, e.g. 0.2@ssp",
            ),
            _flag(
                "--push-direction",
                choices=PUSH_DIRECTIONS,
                default="forward",
                help="the push's direction (default forward; left and right need --dim 3d)",
            ),
            _flag("--push-step", type=int, default=2, help="the step pushed, from 0 (default 2)"),
            _flag(
                "--no-sensor-noise", action="store_true", help="leave out the encoders' noise (0.0015 rad, 0.05 rad/s)"
            ),
            _flag("--out", required=True, help="folder for robustness.json, .csv and .png"),
        ],
        help="walking under model error: a Monte Carlo over the robot the gait was not designed on",
        description="Walk a Gait on robots whose masses, COMs, springs, damping, gear friction, foot friction, floor "
        "stiffness and joint start are drawn within +-PERTURB of the design, with encoder noise and optionally a push "
        "(biped_drake/analysis/robustness.py), in a process pool; report each mode's survival and each sample's steps "
        "before a fall and its reason.",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="biped-drake", description="Design, optimize, simulate and evaluate the semi-active biped on Drake."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True, parser_class=_Parser)
    for add in (
        _add_stand,
        _add_urdf,
        _add_optimize,
        _add_simulate,
        _add_compare,
        _add_frontal,
        _add_energy,
        _add_sweep,
        _add_robustness,
    ):
        add(sub)
    return parser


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
