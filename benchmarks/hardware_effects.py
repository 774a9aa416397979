"""The hardware effects that might explain the paper's 5x: each swept alone on today's step, both
modes, and the electrical ratio (semi-active / powered supply energy per step) against it.

The paper measured the powered robot drawing 5 times the semi-active one's electrical energy (a
ratio of 0.2 to 0.25); the model gives about 1.33 (docs/energy.md). Effects a real robot has and
the model does not, each a config field whose default (0, or the config's gains) is the model:
  sensor offset   robot.sensor_offset_deg (deg), the joint sensors' calibration offsets, a seeded
                  sign per joint (robot.sensor_offset_seed; one line per seed)
  P gain          controller.kp_Nm_per_rad, every joint's times a scale (1); kd held: the
                  AX-12A's stiffness knob, its compliance slope, sets the P gain (32, the
                  default, is about the config's 10 N*m/rad; 2, the stiffest, about 16 times it).
                  Scaling kd too makes the explicit PD chatter at the plant's 1 ms step from
                  about 8 times (the joint torque reversing every sample), a numerical artifact
  backlash        robot.gear_backlash_deg (deg), a dead zone of +-half of it on the PD's position
                  error (sim.control.PdFeedforwardController)
  standby draw    motor.standby_current_A (A), an enabled driver's own supply draw
  no-load current motor.no_load_current_A (A) with motor.count_no_load_current (the existing
                  motor-friction current, added to a powered motor's current)
The first three change the walk (each value walked in both modes); the last two are accounting
of the drive, applied to the baseline walks' logged joint torques, rates and driver gains
(`motor.drive_quantities`, the function the drive's meter evaluates). Energies are over the
walk and its rest after the last step, per step, as every walk figure of the repo.

Walks the committed warm start's gait (`benchmarks/simulate.py`'s `walking_gait`: the default
optimum), sagittal, --steps steps per walk, one walk at a time. Prints one table per effect and
where the ratio crosses 0.25 (linear between swept values), if it does; writes --out/
hardware_effects.png (ratio against each effect, the 0.25 line) and hardware_effects.json.
Usage: python benchmarks/hardware_effects.py [--steps 10] [--out results/hardware_effects]
"""

import argparse
import dataclasses as dc
import math
import sys
from pathlib import Path

import numpy as np

TARGET = 0.25  # the paper's ratio read as 1/4 to 1/5; the figure's line
OFFSET_SEEDS = (0, 1, 2)


def scaled_kp(config, scale: float):
    c = config.controller
    kp = type(c.kp_Nm_per_rad)(**{k: v * scale for k, v in c.kp_Nm_per_rad.as_dict().items()})
    return dc.replace(config, controller=dc.replace(c, kp_Nm_per_rad=kp))


def chatter(log) -> float:
    """The largest share, over the joints, of logged samples where the delivered joint torque's
    change reverses sign (1: it reverses every sample, the explicit PD's numerical chatter)."""
    tau = log.drive.joint_torque
    flips = np.abs(np.diff(np.sign(np.diff(tau, axis=0)), axis=0)) > 0
    return float(flips.mean(axis=0).max())


def effects(config):
    """name -> (axis label with unit, values, config of a value, walks: bool, lines {label: kwargs})."""
    robot = lambda **kw: dc.replace(config, robot=dc.replace(config.robot, **kw))  # noqa: E731
    motor = lambda **kw: dc.replace(config, motor=dc.replace(config.motor, **kw))  # noqa: E731
    return {
        "sensor offset": (
            "joint sensor calibration offset, each joint (deg)",
            [0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0],
            lambda v, seed: robot(sensor_offset_deg=v, sensor_offset_seed=seed),
            True,
            {f"seed {s}": {"seed": s} for s in OFFSET_SEEDS},
        ),
        "P gain": (
            "P gain kp, times the config's (1)",
            [1.0, 2.0, 4.0, 8.0, 16.0],
            lambda v: scaled_kp(config, v),
            True,
            {"": {}},
        ),
        "backlash": (
            "gear backlash, the whole band (deg)",
            [0.0, 0.5, 1.0, 2.0, 4.0],
            lambda v: robot(gear_backlash_deg=v),
            True,
            {"": {}},
        ),
        "standby draw": (
            "enabled driver's standby current (A)",
            [0.0, 0.025, 0.05, 0.1, 0.2],
            lambda v: motor(standby_current_A=v),
            False,
            {"": {}},
        ),
        "no-load current": (
            "no-load current of a powered motor (A)",
            [0.0, 0.05, 0.1, 0.2],
            lambda v: motor(no_load_current_A=v, count_no_load_current=v > 0),
            False,
            {"": {}},
        ),
    }


def supply_per_step(log, motor, steps: int) -> float:
    """Supply energy per step (J) of a walk's logged joint torques, rates and driver gains through
    `motor`'s drive accounting."""
    from biped_drake.analysis.metrics import integrate
    from biped_drake.model.motor import drive_quantities

    d = drive_quantities(log.drive.joint_torque, log.joint_v, log.gains, motor)
    return float(integrate(log.times, d["supply_power"].sum(axis=1))) / steps


def crossing(values, ratios, target=TARGET):
    """The first effect value (linear between swept values) where the ratio reaches `target`, or None."""
    pts = [(v, r) for v, r in zip(values, ratios) if r is not None and math.isfinite(r)]
    for (v0, r0), (v1, r1) in zip(pts, pts[1:]):
        if r0 > target >= r1 or r0 < target <= r1:
            return v0 + (target - r0) * (v1 - v0) / (r1 - r0)
    return pts[0][0] if pts and pts[0][1] == target else None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--out", type=Path, default=Path("results/hardware_effects"))
    args = parser.parse_args()

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from simulate import walking_gait

    from biped_drake.analysis.walk import run_walking, walk_duration_s
    from biped_drake.choices import MODES
    from biped_drake.config import load_config, validate_config
    from biped_drake.progress import between_bars, simulated_time_bar

    config = load_config()
    gait = walking_gait(config)
    table = effects(config)
    steps = args.steps
    walks = {}  # (effect, line, value) -> {mode: (WalkMetrics, WalkRun, torque reversals)}; the baseline once

    def todo():
        jobs = [("baseline", "", 0.0, config)]
        for name, (_, values, make, walked, lines) in table.items():
            for line, kw in lines.items():
                for v in values:
                    cfg = make(v, **kw)
                    if walked and cfg != config:
                        validate_config(cfg, source=f"{name} {v}")
                        jobs.append((name, line, v, cfg))
        return jobs

    jobs = todo()
    say = between_bars(lambda m: print(m, file=sys.stderr, flush=True))
    span = [walk_duration_s(gait, config, steps)] * (2 * len(jobs))
    logs = {}
    with simulated_time_bar(span, "hardware effects"):
        for name, line, v, cfg in jobs:
            pair = {}
            for mode in MODES:
                walk = run_walking(gait, cfg, mode=mode, steps=steps)
                pair[mode] = (walk.metrics, walk.run, chatter(walk.log))
                if name == "baseline":
                    logs[mode] = walk.log
            walks[(name, line, v)] = pair
            (s, s_run, _), (p, p_run, _) = pair["semi-active"], pair["powered"]
            say(
                f"{name} {line} {v:g}: semi {s.electrical_energy_J / steps:.3f} J/step"
                f"{' (fell)' if s_run.fell else ''}, powered {p.electrical_energy_J / steps:.3f} J/step"
                f"{' (fell)' if p_run.fell else ''}"
            )
    base = walks[("baseline", "", 0.0)]
    # the accounting reproduces the walk's own figure (the same function on the same logged inputs)
    for mode, log in logs.items():
        again = supply_per_step(log, config.motor, steps)
        own = base[mode][0].electrical_energy_J / steps
        assert abs(again - own) <= 1e-9 * abs(own), f"{mode}: accounting {again} J/step, walk {own} J/step"

    result = {"steps": steps, "target_ratio": TARGET, "effects": {}}
    for name, (label, values, make, walked, lines) in table.items():
        out = {"label": label, "values": values, "lines": {}}
        for line, kw in lines.items():
            rows = []
            for v in values:
                cfg = make(v, **kw)
                if walked:
                    pair = base if cfg == config else walks[(name, line, v)]
                    e_s = pair["semi-active"][0].electrical_energy_J / steps
                    e_p = pair["powered"][0].electrical_energy_J / steps
                    fell = {m: bool(run.fell) for m, (_, run, _) in pair.items()}
                else:
                    e_s = supply_per_step(logs["semi-active"], cfg.motor, steps)
                    e_p = supply_per_step(logs["powered"], cfg.motor, steps)
                    fell = {m: bool(run.fell) for m, (_, run, _) in base.items()}
                ok = not any(fell.values())
                rows.append(
                    {
                        "value": v,
                        "E_semi_J_per_step": e_s,
                        "E_powered_J_per_step": e_p,
                        "ratio": e_s / e_p if ok else None,
                        "fell": fell,
                        "chatter": max(reversals for _, _, reversals in pair.values()) if walked else None,
                    }
                )
            out["lines"][line] = {"rows": rows, "crossing": crossing(values, [r["ratio"] for r in rows])}
        result["effects"][name] = out

    for name, out in result["effects"].items():
        print(f"\n{name}: {out['label']}")
        print("| line | value | E semi (J/step) | E powered (J/step) | ratio | fell | torque reversals |")
        print("|---|---|---|---|---|---|---|")
        for line, data in out["lines"].items():
            for r in data["rows"]:
                fell = ", ".join(m for m, f in r["fell"].items() if f) or "-"
                ratio = f"{r['ratio']:.3f}" if r["ratio"] is not None else "-"
                flips = f"{r['chatter']:.2f}" if r["chatter"] is not None else "-"
                print(
                    f"| {line or '-'} | {r['value']:g} | {r['E_semi_J_per_step']:.3f} | "
                    f"{r['E_powered_J_per_step']:.3f} | {ratio} | {fell} | {flips} |"
                )
            c = data["crossing"]
            low = min((r for r in data["rows"] if r["ratio"] is not None), key=lambda r: r["ratio"], default=None)
            where = f"ratio {TARGET} at {c:.3g}" if c is not None else f"ratio never {TARGET}"
            lowest = f"; lowest {low['ratio']:.3f} at {low['value']:g}" if low else ""
            print(f"{name} {line}: {where}{lowest}")
    write_figure(result, args.out)
    return 0


def write_figure(result: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from biped_drake.io import write_json

    out.mkdir(parents=True, exist_ok=True)
    names = list(result["effects"])
    fig, axes = plt.subplots(1, len(names), figsize=(3.6 * len(names), 3.6), sharey=True)
    for ax, name in zip(axes, names):
        e = result["effects"][name]
        for line, data in e["lines"].items():
            xs = [r["value"] for r in data["rows"] if r["ratio"] is not None]
            ys = [r["ratio"] for r in data["rows"] if r["ratio"] is not None]
            ax.plot(xs, ys, "o-", label=line or None)
            fell = [r["value"] for r in data["rows"] if r["ratio"] is None]
            if fell:
                ax.plot(fell, [TARGET] * len(fell), "kx", label="a walk fell")
        ax.axhline(TARGET, color="r", ls="--", lw=1, label=f"ratio {TARGET}")
        ax.axhline(1.0, color="0.6", ls=":", lw=1)
        ax.set_xlabel(e["label"])
        ax.set_title(name)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("electrical ratio, semi-active / powered (J/J)")
    axes[0].set_ylim(bottom=0.0)
    fig.suptitle(
        f"Hardware effects on today's step: supply energy per step, {result['steps']} sagittal steps per walk",
        fontsize=10,
    )
    fig.tight_layout()
    tmp = out / ".hardware_effects.tmp.png"
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(out / "hardware_effects.png")
    write_json(out / "hardware_effects.json", result)
    print(f"\nwrote {out / 'hardware_effects.png'}, {out / 'hardware_effects.json'}")


if __name__ == "__main__":
    sys.exit(main())
