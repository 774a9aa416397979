"""The commands on the robot alone, with no Gait: `stand` and `urdf` (`commands.py` has the
others and the helpers these share)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from biped_drake.commands import EXIT_FELL, CliError, read_config, save_replay_html, start_meshcat, writable_folder


def stand_command(args) -> int:
    """`biped-drake stand`: posture 1 held under PD + feedforward; its metrics printed; EXIT_FELL if it falls."""
    from biped_drake.io import write_json
    from biped_drake.sim.standing import run_standing

    config = read_config(args.config)
    if args.out:
        writable_folder(args.out)
    from biped_drake.model.postures import solve_postures

    solve_postures(config)  # a robot that cannot stand is refused before the run starts (IK cached)
    meshcat = start_meshcat(args)
    from biped_drake.progress import simulated_time_bar

    with simulated_time_bar([args.duration], f"stand {args.dim}"):
        result = run_standing(config, dim=args.dim, springs=args.springs, duration_s=args.duration, meshcat=meshcat)
    m = result.metrics
    if args.out:
        from biped_drake.analysis.plots import plot_standing

        paths = [write_json(Path(args.out) / "stand.json", m), plot_standing(result, Path(args.out) / "stand.png")]
        if not args.json:
            print("wrote " + ", ".join(str(p) for p in paths))
    save_replay_html(meshcat, args.html, result.pelvis_xyz)
    if args.json:
        print(json.dumps(m))
    else:
        print(
            f"stand {m['dim']} springs={m['springs']} {m['duration_s']:.2f} s: fell={m['fell']} "
            f"pelvis drift {1e3 * m['max_pelvis_drift_m']:.3f} mm, foot slip {1e3 * m['max_foot_slip_m']:.3f} mm, "
            f"real-time factor {m['real_time_factor']:.2f}"
        )
    if m["fell"]:
        print(
            f"error: the robot fell while standing (pelvis down to {m['min_pelvis_height_m']:.3f} m)", file=sys.stderr
        )
        return EXIT_FELL
    return 0


def urdf_command(args) -> int:
    """`biped-drake urdf`: the URDF the config makes, checked by parsing, written atomically."""
    from biped_drake.io import write_atomic
    from biped_drake.model.plant import parsed_urdf

    config = read_config(args.config)
    out = Path(args.out)
    if out.is_dir():
        raise CliError(f"--out {out}: a folder; expected the URDF file's path")
    writable_folder(out.parent if out.exists() else out)
    text, handles = parsed_urdf(config)
    try:
        write_atomic(out, text)
    except OSError as e:
        raise CliError(f"--out {out}: cannot write there ({e.strerror})") from None
    plant = handles.plant
    mass = plant.CalcTotalMass(plant.CreateDefaultContext())
    print(f"wrote {out}: {plant.num_bodies() - 1} links, {plant.num_actuators()} motors, total mass {mass:.4g} kg")
    return 0
