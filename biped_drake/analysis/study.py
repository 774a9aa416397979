"""The energy study (`biped-drake energy`): readings (damping, drive type) x powered baselines.

For each reading: the optimal step (from the default guess, `optimize_simultaneous`), then the
walk semi-active and powered, sagittal, `steps` steps each. Baselines:
  a  the same gait with the springs removed, every driver on, the feedforward from the Gait's
     own closed-chain split (the paper's experiment);
  c  the same, with the open-chain feedforward a real robot's controller has
     (`sim.walking.open_chain_feedforward`).
  b' the powered robot's best gait of the semi-active step's family: the step's parameters
     re-optimized, from the semi-active optimum, for the powered cost (`optimization.cost:
     powered_torque_squared`: the motion with the springs removed, every driver on), then walked
     powered. The springs only shape the motion; the family keeps the passive swing's dynamics, so
     this bounds the true powered optimum (b) from above. (b) itself, the powered robot's own
     optimal gait, is `optimization.swing: powered` (configs/readings/powered_optimum.yaml),
     measured by benchmarks/energy_table.py, not by this study (docs/energy.md).
Readings that differ only in `motor.drive` share their gait and their walks (the drive type
changes no dynamics); their supply power is the drive's, from the logged joint torques, rates and
driver gains (`motor.drive_quantities`, the function the drive's port evaluates).
"""

from __future__ import annotations

import dataclasses as dc
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from biped_drake.analysis.metrics import integrate
from biped_drake.choices import MODES, PITCH_JOINTS
from biped_drake.config import BipedConfig, dump_config, load_config
from biped_drake.model.motor import drive_quantities

BASELINES = {
    "a": "springs removed, the Gait's feedforward",
    "b'": "the powered robot's best gait of the step's family",
    "c": "springs removed, open-chain feedforward",
}
DEFAULT_READINGS = (
    "configs/paper.yaml",
    "configs/readings/servo_regenerative.yaml",
    "configs/readings/servo_linear_amplifier.yaml",
    "configs/readings/servo_torque_drive.yaml",
    "configs/readings/servo_gear_friction.yaml",
    "configs/readings/mechanical_damping.yaml",
    "configs/readings/mechanical_damping_paper_zmp.yaml",
)


def _dynamics_key(config: BipedConfig) -> str:
    return dump_config(dc.replace(config, motor=dc.replace(config.motor, drive="pwm")))


def _supply_per_step(log, motor, steps: int) -> tuple[float, float]:
    d = drive_quantities(log.tau, log.joint_v, log.gains, motor)
    return (
        float(integrate(log.times, d["supply_power"].sum(axis=1))) / steps,
        float(integrate(log.times, np.abs(d["joint_power"]).sum(axis=1))) / steps,
    )


# the study's walks: (label, mode, feedforward); b' walks the powered robot's own optimal gait
WALKS = (
    ("semi", "semi-active", "gait"),
    ("a", "powered", "gait"),
    ("b'", "powered", "gait"),
    ("c", "powered", "open_chain"),
)
# per gait (readings that share one count once): its step, b's step, and its walks
STAGES = 2 + len(WALKS)


def _design_and_walk(config, steps: int, bar, log) -> dict:
    """One distinct gait's stages: the optimal step, the powered robot's own (b'), and the walks of
    WALKS, each a stage of `bar`. {"gait", "feasible", "gait_b" (None: no step), "walks" (label ->
    Walk, None for a fall without numbers)}, or {"error"} when no step is found."""
    from biped_drake.analysis.walk import run_walking
    from biped_drake.design.optimizer.simultaneous import optimize_simultaneous
    from biped_drake.design.optimizer.solution import solution_gait
    from biped_drake.design.optimizer.step_models import StepModels, StepOptimizationError
    from biped_drake.sim.walking import WalkingError

    start = time.perf_counter()
    entry = {}
    stages_before = bar.n
    try:
        models = StepModels(config)
        sol = optimize_simultaneous(config, models=models, log=lambda m: None)
        gait = solution_gait(sol, models)
        entry["gait"] = gait
        ok = gait.info["evaluation"]["feasible"] and gait.info["evaluation_powered"]["feasible"]
        entry["feasible"] = bool(ok)
        log(
            f"    optimize: J = {sol.J:.4f} N^2*m^2*s, durations {'/'.join(f'{d:.2f}' for d in sol.shooting.durations)} s, "
            f"evaluator feasible {ok} [{time.perf_counter() - start:.0f} s]"
        )
        bar.update(1)
        powered_config = dc.replace(config, optimization=dc.replace(config.optimization, cost="powered_torque_squared"))
        pe = StepModels(powered_config)
        try:
            bsol = optimize_simultaneous(powered_config, models=pe, warm_start=gait, log=lambda m: None)
            entry["gait_b"] = solution_gait(bsol, pe)
            log(
                f"    b': powered J = {bsol.J:.4f} N^2*m^2*s (the semi-active optimum's: "
                f"{gait.info['step_energy']['powered']['J_tau']:.4f})"
            )
        except StepOptimizationError as e:
            entry["gait_b"] = None
            log(f"    b': no step ({str(e).splitlines()[0]})")
        bar.update(1)
        walks = {}
        for label, mode, ff in WALKS:
            if label == "b'" and entry["gait_b"] is None:
                bar.update(1)
                continue
            try:
                g = entry["gait_b"] if label == "b'" else gait
                walk = run_walking(g, config, mode=mode, steps=steps, feedforward=ff)
            except WalkingError:
                walk = None  # counted as a fall, without numbers
            walks[label] = walk
            log(
                f"    walk {label}: fell {walk is None or walk.run.fell}, "
                f"{100 * (walk.metrics.distance_m if walk is not None else math.nan):.1f} cm, "
                f"{walk.metrics.electrical_energy_J if walk is not None else math.nan:.2f} J"
            )
            bar.update(1)
        entry["walks"] = walks
    except StepOptimizationError as e:
        entry = {"error": str(e).splitlines()[0]}
        log(f"    no step: {entry['error']}")
    bar.update(stages_before + STAGES - bar.n)  # the stages a failed step skipped
    return entry


def _baseline_rows(name: str, config, entry: dict, steps: int) -> list[dict]:
    """The study table's rows of one reading: each powered baseline walked against the semi-active
    walk, the supply energy per step recomputed through the reading's drive (`_supply_per_step`)."""
    gait = entry["gait"]
    semi = entry["walks"]["semi"]
    weight = float(gait.info["mass_kg"]) * 9.81
    rows = []
    for b in ("a", "b'", "c"):
        if b not in entry["walks"]:
            continue
        walk = entry["walks"][b]
        g = entry["gait_b"] if b == "b'" else gait
        row = {
            "reading": name,
            "drive": config.motor.drive,
            "baseline": b,
            "durations_s": [float(d) for d in g.info["durations_s"]],
            "J": float(g.info["step_energy"]["semi-active"]["J_tau"]),
            "J_powered": float(g.info["step_energy"]["powered"]["J_tau"]),
            "K_Nm_per_rad": {j: float(g.springs.stiffness[j]) for j in PITCH_JOINTS},
            "feasible": entry["feasible"],
            "fell": bool(semi is None or semi.run.fell or walk is None or walk.run.fell),
            "min_cop_margin_per_foot_m": min(
                min(g.info[e]["min_cop_margin_by_foot_m"].values()) for e in ("evaluation", "evaluation_powered")
            ),
        }
        if semi is not None and walk is not None:
            e_semi, mech_semi = _supply_per_step(semi.log, config.motor, steps)
            e_pow, mech_pow = _supply_per_step(walk.log, config.motor, steps)
            row.update(
                {
                    "E_semi_J_per_step": e_semi,
                    "E_powered_J_per_step": e_pow,
                    "ratio": e_semi / e_pow,
                    "C_et_semi": e_semi * steps / (weight * semi.metrics.distance_m),
                    "C_et_powered": e_pow * steps / (weight * walk.metrics.distance_m),
                    "mechanical_ratio": mech_semi / mech_pow,
                    "speed_semi_cm_s": 100 * semi.metrics.speed_m_s,
                    "speed_powered_cm_s": 100 * walk.metrics.speed_m_s,
                }
            )
        rows.append(row)
    return rows


def run_study(readings, *, steps: int = 10, root: Path, log=print, progress: bool = True) -> dict:
    """Rows of the study table and the design-level energies per reading (see module docstring).
    progress: a bar on stderr over the study's stages, STAGES per distinct gait (the readings
    that differ only in the drive share theirs), with the time left; `log`'s lines print clear
    of it."""
    from tqdm import tqdm

    from biped_drake.design.checks.energy import passive_leg_share, step_energy
    from biped_drake.progress import between_bars

    cache, rows, designs, shares = {}, [], {}, {}
    total = len(readings)
    configs = [load_config(root / path if not Path(path).is_absolute() else path) for path in readings]
    gaits = len({_dynamics_key(c) for c in configs})
    bar = tqdm(total=STAGES * gaits, desc="energy study", unit="stage", file=sys.stderr, disable=not progress)
    log = between_bars(log) if progress else log
    for n, (path, config) in enumerate(zip(readings, configs), 1):
        name = Path(path).stem
        key = _dynamics_key(config)
        log(
            f"[{n}/{total}] {name}: {config.motor.name}, {config.motor.drive} drive, damping "
            f"{config.robot.joint_damping_Nms_per_rad:g} + {config.motor.back_emf_damping_Nms_per_rad:.4g} while on N*m*s/rad"
        )
        if key not in cache:
            cache[key] = _design_and_walk(config, steps, bar, log)
        entry = cache[key]
        if "error" in entry:
            rows.append({"reading": name, "drive": config.motor.drive, "baseline": "-", "error": entry["error"]})
            continue
        designs[name] = {mode: step_energy(entry["gait"], config, mode=mode) for mode in MODES}
        shares[name] = passive_leg_share(entry["gait"], designs[name]["powered"])
        rows += _baseline_rows(name, config, entry, steps)
    bar.close()
    return {"rows": rows, "designs": designs, "passive_share": shares, "steps": steps}


def table_markdown(study: dict) -> str:
    head = (
        "| reading | drive | baseline | SSP/DSP1/DSP2 (s) | J semi / powered (N²·m²·s) | K ankle/knee/hip (N·m/rad) | "
        "E semi (J/step) | E powered (J/step) | ratio | C_et semi | C_et powered | \\|mech\\| ratio | "
        "least CoP margin per foot (mm) |"
    )
    lines = [head, "|" + "---|" * 13]
    for r in study["rows"]:
        if "error" in r:
            lines.append(f"| {r['reading']} | {r['drive']} | - | no step: {r['error']} |" + " |" * 9)
            continue
        k = r["K_Nm_per_rad"]
        d = "/".join(f"{x:.2f}" for x in r["durations_s"])
        if "ratio" not in r or r["fell"]:
            why = "fell" if r["fell"] else "no walk"
            flag = "" if r["feasible"] else " (evaluator: infeasible)"
            lines.append(
                f"| {r['reading']} | {r['drive']} | {r['baseline']} | {d} | {r['J']:.4f} / {r['J_powered']:.4f}{flag} | "
                f"{k['ankle_pitch']:.3f}/{k['knee']:.3f}/{k['hip_pitch']:.3f} | {why} |"
                + " |" * 5
                + f" {1e3 * r['min_cop_margin_per_foot_m']:.1f} |"
            )
            continue
        lines.append(
            f"| {r['reading']} | {r['drive']} | {r['baseline']} | {d} | {r['J']:.4f} / {r['J_powered']:.4f} | "
            f"{k['ankle_pitch']:.3f}/{k['knee']:.3f}/{k['hip_pitch']:.3f} | {r['E_semi_J_per_step']:.3f} | "
            f"{r['E_powered_J_per_step']:.3f} | {r['ratio']:.3f} | {r['C_et_semi']:.2f} | "
            f"{r['C_et_powered']:.2f} | {r['mechanical_ratio']:.3f} | {1e3 * r['min_cop_margin_per_foot_m']:.1f} |"
        )
    return "\n".join(lines) + "\n"


def write_study(study: dict, out: Path) -> list[Path]:
    """energy.md, energy.json and one attribution figure per reading with a step (atomic)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from biped_drake.design.checks.energy import attribution_figure
    from biped_drake.io import write_atomic, write_json

    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, energies in study["designs"].items():
        fig = attribution_figure(
            energies,
            f"{name}: supply energy of one designed step per joint and cause "
            f"(drive model, {energies['semi-active']['drive']})",
        )
        path = out / f"attribution_{name}.png"
        tmp = out / f".attribution_{name}.tmp.png"
        fig.savefig(tmp, dpi=110)
        plt.close(fig)
        tmp.replace(path)
        written.append(path)
    md = [
        "# Energy study: readings x powered baselines",
        "",
        f"Sagittal, {study['steps']} steps per walk; energies per step from the drives' supply power. "
        "Baselines: "
        + "; ".join(f"{k}: {v}" for k, v in BASELINES.items())
        + "; b (the powered robot's own optimum, any motion) is bounded by a, not built (docs/energy.md).",
        "",
        table_markdown(study),
        "",
        "Design-level (one step of the Gait through the drive model, per cause; figures attribution_*.png):",
        "",
    ]
    for name, e in study["designs"].items():
        s, p = e["semi-active"], e["powered"]
        causes = ", ".join(
            f"{c} {sum(s['causes'][c]['supply_J']):.3f}/{sum(p['causes'][c]['supply_J']):.3f}" for c in s["causes"]
        )
        share = study["passive_share"][name]
        md.append(
            f"- {name}: supply {s['supply_J']:.3f} J semi-active / {p['supply_J']:.3f} J powered "
            f"(copper {s['copper_J']:.3f}/{p['copper_J']:.3f} J); by cause (semi/powered, J): {causes}. "
            f"The joints the semi-active step leaves off draw {share:.3f} J of the powered step "
            f"({100 * share / p['supply_J']:.0f} %): switching them off saves no more; any saving beyond "
            f"must come from the springs unloading the active leg."
        )
    written.append(write_atomic(out / "energy.md", "\n".join(md) + "\n"))
    plain = json.loads(json.dumps(study, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))
    written.append(write_json(out / "energy.json", plain))
    return written


def main_study(readings, *, steps: int, out: Path, root: Path) -> int:
    study = run_study(readings, steps=steps, root=root, log=lambda m: print(m, file=sys.stderr, flush=True))
    write_study(study, out)
    print(table_markdown(study))
    return 0
