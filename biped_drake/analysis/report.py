"""`compare`: the same Gait walked semi-active and powered; figures, tables and metrics (section VI)."""

from __future__ import annotations

import html
import math
import re
from pathlib import Path

import numpy as np

from biped_drake.choices import LEGS, MODE_KEYS, MODES, STEP_PHASES, key_mode, mode_key
from biped_drake.io import write_atomic, write_json

TABLE_III = [
    ("Human", 0.2),
    ("Our semi-active biped (paper, hardware)", 1.81),
    ("T.U. Delft's Denise", 5.3),
    ("Honda's Asimo", 3.2),
    ("Cornell's powered biped", 0.2),
]


def replay_name(mode: str) -> str:
    """The file name of a mode's replay in the report folder: replay_semi_active.html, replay_powered.html."""
    return f"replay_{mode.replace('-', '_')}.html"


def compare_modes(
    gait, config, *, dim="sagittal", steps=10, out: Path, progress=True, gait3d=None, replay=False
) -> dict:
    """Walk both modes, write report.md, report.html, PNG figures and metrics.json into `out`.
    dim "3d": `gait3d`, the Gait3D of `gait` (it holds both modes' torques; the frontal figure draws it).
    progress: a bar over the walks' simulated seconds on stderr (`biped_drake.progress`).
    replay: each walk recorded on a Meshcat (the robot and its foot contact forces,
    `analysis.replay`) and written as a standalone page, `replay_name(mode)`, which report.html
    embeds; the summary's "replays" names them. Without it the walks' diagrams have no visualizer.
    The summary holds each mode's `Walk` ("semi_active", "powered"); metrics.json is its
    `summary_json`."""
    from biped_drake.analysis.walk import run_walking, walk_duration_s
    from biped_drake.progress import simulated_time_bar

    out = Path(out)
    if dim == "3d" and gait3d is None:
        raise ValueError("dim = '3d' compares a Gait3D of the gait: pass gait3d (design.frontal.builder.build_gait_3d)")
    walks, pages = {}, {}
    meshcat = None
    if replay:
        from biped_drake.analysis import replay as recording

        meshcat = recording.recorder()
    with simulated_time_bar(
        [walk_duration_s(gait, config, steps)] * len(MODES),
        f"compare {dim}, {steps} step{'s' if steps != 1 else ''}",
        disable=not progress,
    ):
        for mode in MODES:
            if meshcat is not None:
                recording.clear(meshcat)
            walks[mode] = run_walking(gait, config, mode=mode, dim=dim, steps=steps, gait3d=gait3d, meshcat=meshcat)
            if meshcat is not None:
                pages[replay_name(mode)] = recording.recording_html(meshcat, walks[mode].log.pelvis)
    semi, powered = walks["semi-active"].metrics, walks["powered"].metrics
    summary = {
        "semi_active": walks["semi-active"],
        "powered": walks["powered"],
        "electrical_ratio": semi.electrical_energy_J / powered.electrical_energy_J
        if powered.electrical_energy_J > 0
        else math.nan,
        "mechanical_abs_ratio": semi.mechanical_abs_energy_J / powered.mechanical_abs_energy_J
        if powered.mechanical_abs_energy_J > 0
        else math.nan,
        "gait": {k: gait.info.get(k) for k in ("method", "solver", "J", "durations_s")},
        "springs": gait.springs.as_summary(),
    }
    if gait3d is not None:
        from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d

        summary["springs"] = gait3d.springs.as_summary()  # with the frontal springs designed in 3D
        summary["frontal_design"] = gait3d.info
        summary["gait3d_evaluation"] = {mode_key(m): evaluate_gait_3d(gait, gait3d, config, m).to_json() for m in MODES}
    if pages:
        summary["replays"] = {mode_key(mode): replay_name(mode) for mode in MODES}
    out.mkdir(parents=True, exist_ok=True)
    figures = write_figures(gait, config, walks, out, gait3d=gait3d)
    for name, page in pages.items():
        write_atomic(out / name, page)
    text = report_markdown(summary, figures, config)
    md = write_atomic(out / "report.md", text)
    write_atomic(out / "report.html", markdown_to_html(text))
    from biped_drake.gait import to_plain

    write_json(out / "metrics.json", to_plain(summary_json(summary)))
    return {"summary": summary, "report": str(md), "figures": figures}


def summary_json(summary: dict) -> dict:
    """`compare_modes`' summary as metrics.json holds it (and `compare --json` prints it, through
    `gait.to_plain`): each mode's Walk as its to_json(), in its place."""
    return summary | {mode: summary[mode].to_json() for mode in MODE_KEYS}


def write_figures(gait, config, walks, out: Path, gait3d=None) -> dict:
    """The report's figures, of `walks` (mode -> Walk), as PNGs into `out`; returns name -> file."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from biped_drake.analysis.plots import figure_bytes, per_joint_energy_figure

    def save(fig, name):
        write_atomic(out / name, figure_bytes(fig))
        plt.close(fig)
        return name

    dim = walks["semi-active"].run.dim
    figs = {"stick": save(stick_figure(gait, config), "stick_figures.png")}
    if dim == "3d":
        figs["frontal"] = save(frontal_stick_figure(gait, config, gait3d), "stick_figures_frontal.png")
    figs["power"] = save(power_figure(walks, config), "power.png")
    figs["per_joint_energy"] = save(per_joint_energy_figure(walks), "per_joint_energy.png")
    if dim == "3d":
        figs["zmp"] = save(zmp_ground_figure(walks["semi-active"], config), "zmp.png")
    else:
        figs["zmp"] = save(zmp_figure(walks["semi-active"], config), "zmp.png")
    log = walks["semi-active"].log
    # desired vs simulated joint angles (semi-active) and spring torques
    rows = int(math.ceil(len(log.joint_names) / 3))
    fig, axes = plt.subplots(rows, 3, figsize=(10, 2.5 * rows), sharex=True)
    for i, name in enumerate(log.joint_names):
        a = axes.flat[i]
        a.plot(log.times, np.degrees(log.desired[:, i]), "k--", lw=0.8, label="desired")
        a.plot(log.times, np.degrees(log.joint_q[:, i]), lw=0.8, label="simulated")
        a.set_title(name, fontsize=9)
        a.set_ylabel("angle (deg)", fontsize=8)
    for a in axes[-1]:
        a.set_xlabel("time (s)")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle("Semi-active walking: desired vs simulated joint angles")
    figs["tracking"] = save(fig, "tracking.png")

    fig, ax = plt.subplots(figsize=(9, 3.5))
    for i, name in enumerate(log.joint_names):
        ax.plot(log.times, log.spring_torque[:, i], lw=0.8, label=name)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("spring torque (N*m)")
    ax.set_title("Semi-active walking: spring torques K (theta - rest) per joint")
    ax.legend(fontsize=7, ncol=3)
    figs["springs"] = save(fig, "spring_torques.png")
    return figs


def stick_figure(gait, config, frames: int = 12):
    """Consecutive stick figures of one step, sagittal view (Fig. 2 / Fig. 5), shifted apart."""
    import matplotlib.pyplot as plt

    from biped_drake.design.batched.planar import PlanarBiped
    from biped_drake.model.dynamics import SagittalDynamics

    pb = PlanarBiped(SagittalDynamics(config).handles)
    fig, ax = plt.subplots(figsize=(10, 3.2))
    colors = {0: "tab:blue", 1: "tab:orange", 2: "tab:green"}
    shift = 0.06
    for i, t in enumerate(np.linspace(gait.phase_times[0], gait.phase_times[3], frames)):
        p, q, _, _ = gait.sample(t)
        _, origins, _ = pb.frames(q)
        for leg, ls in (("left", "-"), ("right", "--")):
            chain = np.array([origins[pb.by_name[n]] for n in ("pelvis", f"{leg}_shank", f"{leg}_ankle_link")])
            ax.plot((chain[:, 0] + i * shift) * 100, chain[:, 1] * 100, ls, color=colors[p], lw=1.2)
        ax.text((q[0] + i * shift) * 100, 23, f"{t:.2f} s", ha="center", fontsize=7)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_ylim(-1, 26)
    ax.set_xlabel(f"forward y (cm), frame k drawn {100 * shift:.0f} k cm to the right")
    ax.set_ylabel("height z (cm)")
    ax.set_title("One step, sagittal view (solid: left leg, dashed: right; blue SSP, orange DSP1, green DSP2)")
    return fig


def frontal_stick_figure(gait, config, gait3d, frames: int = 9):
    """Fig. 5, frontal view: the 3D gait's legs seen from behind over one step (lateral sway),
    frames shifted apart; hips, knees, ankles from the 3D plant, along `gait3d`."""
    import matplotlib.pyplot as plt

    from biped_drake.config import LEGS
    from biped_drake.model.plant import make_biped_plant

    g3 = gait3d
    handles = make_biped_plant(config, dim="3d", springs="none")
    plant = handles.plant
    context = plant.CreateDefaultContext()
    body = {
        n: plant.GetBodyByName(n, handles.model)
        for n in [f"{leg}_{part}" for leg in LEGS for part in ("thigh", "shank", "ankle_link")] + ["pelvis"]
    }
    fig, ax = plt.subplots(figsize=(10, 3.2))
    colors = {0: "tab:blue", 1: "tab:orange", 2: "tab:green"}
    shift = 0.16
    for k, t in enumerate(np.linspace(gait.phase_times[0], gait.phase_times[3], frames)):
        i = int(np.argmin(np.abs(gait.time - t)))
        plant.SetPositions(context, g3.q[i])
        at = {n: plant.EvalBodyPoseInWorld(context, b).translation() for n, b in body.items()}
        hips = np.array([at[f"{leg}_thigh"] for leg in LEGS])
        ax.plot((hips[:, 0] + k * shift) * 100, hips[:, 2] * 100, "k-", lw=1.5)
        for leg, ls in (("left", "-"), ("right", "--")):
            chain = np.array([at[f"{leg}_{part}"] for part in ("thigh", "shank", "ankle_link")])
            ax.plot((chain[:, 0] + k * shift) * 100, chain[:, 2] * 100, ls, color=colors[int(gait.phase[i])], lw=1.2)
        ax.text((k * shift) * 100, 24, f"{gait.time[i]:.2f} s", ha="center", fontsize=7)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_ylim(-1, 26)
    ax.set_xlabel(f"sideways x (cm), frame k drawn {100 * shift:.0f} k cm to the right")
    ax.set_ylabel("height z (cm)")
    ax.set_title(
        f"One step, frontal view, sway {100 * g3.sway_amplitude_m:.1f} cm (solid: left leg, dashed: right; "
        "blue SSP, orange DSP1, green DSP2)",
        fontsize=9,
    )
    return fig


def zmp_ground_figure(walk, config):
    """3D: the ZMP path on the floor among the soles in contact (their outlines every 0.25 s), of a Walk."""
    import matplotlib.pyplot as plt

    from biped_drake.analysis.metrics import zmp_xy_from_feet

    log = walk.log
    fig, ax = plt.subplots(figsize=(9, 4))
    fz = np.nan_to_num(log.feet[:, [2, 8]])
    hw, hl = config.foot.width_m / 2, config.foot.length_m / 2
    step = max(1, int(round(0.25 / np.median(np.diff(log.times)))))
    for i in range(0, len(log.times), step):
        for k, leg in enumerate(LEGS):
            if fz[i, k] > 0:  # the soles the ZMP metric's polygon holds
                x, y = log.foot_xyz[leg][i, :2]
                ax.add_patch(
                    plt.Rectangle(
                        ((y - hl) * 100, (x - hw) * 100), 2 * hl * 100, 2 * hw * 100, fill=False, color="0.6", lw=0.5
                    )
                )
    zmp = zmp_xy_from_feet(log.feet)
    ax.plot(zmp[:, 1] * 100, zmp[:, 0] * 100, lw=0.8, label="ZMP (simulated contact forces)")
    ax.set_aspect("equal")
    ax.set_xlabel("forward y (cm)")
    ax.set_ylabel("sideways x (cm)")
    ax.set_title(f"{walk.run.mode} walking (3D): ZMP path and the soles in contact (grey, every 0.25 s)")
    ax.legend(fontsize=8)
    return fig


def power_figure(walks, config):
    """Fig. 6: total electrical and |mechanical| power of all motors, per mode (`walks`: mode -> Walk)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    for mode, walk in walks.items():
        log, m = walk.log, walk.metrics
        p_el, p_mech = log.drive.supply_power, log.drive.joint_power
        axes[0].plot(log.times, p_el.sum(axis=1), label=f"{mode} ({m.electrical_energy_J:.1f} J)", lw=0.9)
        axes[1].plot(log.times, np.abs(p_mech).sum(axis=1), label=f"{mode} ({m.mechanical_abs_energy_J:.2f} J)", lw=0.9)
    axes[0].set_ylabel("electrical power (W)")
    axes[1].set_ylabel("|mechanical power| (W)")
    axes[1].set_xlabel("time (s)")
    for a in axes:
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    axes[0].set_title(f"Fig. 6 (simulated): total power of all motors, {config.motor.name}")
    return fig


def zmp_figure(walk, config):
    """ZMP from the simulated contact forces inside the support polygon, over time, of a Walk."""
    import matplotlib.pyplot as plt

    from biped_drake.analysis.metrics import zmp_from_feet
    from biped_drake.model.support import support_interval

    log = walk.log
    fig, ax = plt.subplots(figsize=(9, 3.5))
    zmp = zmp_from_feet(log.feet)
    fz = np.nan_to_num(log.feet[:, [2, 8]])
    # the soles bearing any load, as in the ZMP metric (metrics.walking_metrics)
    bounds = np.array(
        [
            support_interval(
                [log.foot_xyz["left"][i, 1], log.foot_xyz["right"][i, 1]], fz[i] > 0, config.foot.length_m / 2
            )
            for i in range(len(log.times))
        ]
    )
    ax.fill_between(log.times, bounds[:, 0] * 100, bounds[:, 1] * 100, color="0.85", label="support polygon")
    ax.plot(log.times, zmp * 100, lw=0.8, label="ZMP (simulated contact forces)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("forward y (cm)")
    ax.set_title(f"{walk.run.mode} walking: ZMP and the support polygon")
    ax.legend(fontsize=8)
    return fig


def _gait3d_lines(evaluation) -> list[str]:
    """The 3D gait's design checks (design.checks.evaluate_3d.evaluate_gait_3d), one row per mode."""
    if not evaluation:
        return []
    rows = [
        "## The 3D gait at design level (its own grid)",
        "",
        "| mode | feasible | friction / mu_s | ZMP margin (mm) | clearance (mm) | periodicity (rad) | passive torque / peak |",
        "|---|---|---|---|---|---|---|",
    ]
    for mode, r in evaluation.items():
        verdict = "yes" if r["feasible"] else f"no ({r['first_failing_check']})"
        rows.append(
            f"| {key_mode(mode)} | {verdict} | {r['max_friction_ratio']:.3f} / {r['mu_s']:.2f} | "
            f"{1e3 * r['min_zmp_margin_m']:.2f} | {1e3 * r['min_clearance_m']:.2f} | "
            f"{r['periodicity_error_rad']:.1e} | {100 * r['max_passive_torque_ratio']:.2f} % |"
        )
    return rows + [""]


# the per-joint table's columns per mode: (JointEnergy field, the walk's total it adds up to, header)
PER_JOINT_COLUMNS = (
    ("supply_J", "electrical_energy_J", "supply (J)"),
    ("copper_loss_J", "copper_loss_J", "copper loss (J)"),
    ("positive_work_J", "mechanical_positive_work_J", "positive work (J)"),
)


def per_joint_lines(metrics: dict) -> list[str]:
    """A Markdown table of the walks' energy per joint (`metrics`: mode -> WalkMetrics, all of one
    robot): a row per joint, for each mode its supply energy, copper loss and positive mechanical
    work (J, over the whole log), and a last row of the walks' totals, which the joints add up to."""
    modes = list(metrics)
    head = [f"{mode} {header}" for mode in modes for _, _, header in PER_JOINT_COLUMNS]
    rows = ["| joint | " + " | ".join(head) + " |", "|---" * (1 + len(head)) + "|"]
    for joint in metrics[modes[0]].per_joint:
        cells = [getattr(metrics[m].per_joint[joint], f) for m in modes for f, _, _ in PER_JOINT_COLUMNS]
        rows.append(f"| {joint} | " + " | ".join(f"{c:.3f}" for c in cells) + " |")
    totals = [getattr(metrics[m], total) for m in modes for _, total, _ in PER_JOINT_COLUMNS]
    rows.append("| **all joints** | " + " | ".join(f"**{c:.3f}**" for c in totals) + " |")
    return rows


def replay_lines(replays) -> list[str]:
    """The replays' section: a link per mode's page (in report.html, the page embedded too)."""
    if not replays:
        return []
    rows = [
        "## Replays (Meshcat: drag to turn, scroll to zoom; Open Controls, Animation, to play again)",
        "",
        "Green arrows: the contact force at each foot corner in contact.",
        "",
    ]
    for mode, page in replays.items():
        rows += [f"[{key_mode(mode)} walk]({page})", ""]
    return rows


def _table_rows(walk) -> list[tuple[str, str, object]]:
    """(label, format, value) of each row of the report's table, of one Walk."""
    m, run = walk.metrics, walk.run
    return [
        ("steps completed", "{}", run.steps_completed),
        ("fell", "{}", run.fell),
        ("pelvis travel (m)", "{:.4f}", m.distance_m),
        ("speed (m/s)", "{:.4f}", m.speed_m_s),
        ("electrical energy (J)", "{:.2f}", m.electrical_energy_J),
        ("of which copper loss i^2 R (J)", "{:.2f}", m.copper_loss_J),
        ("gear loss (J)", "{:.2f}", m.gear_loss_J),
        ("gear dry-friction loss (J)", "{:.2f}", m.gear_friction_loss_J),
        ("samples at the supply voltage (fraction)", "{:.4f}", m.supply_saturated_fraction),
        ("positive mechanical work (J)", "{:.3f}", m.mechanical_positive_work_J),
        (r"integral of \|mechanical power\| (J)", "{:.3f}", m.mechanical_abs_energy_J),  # \| : a pipe in a cell
        ("C_et (electrical / (m g d))", "{:.2f}", m.C_et),
        ("ZMP inside support polygon (fraction)", "{:.4f}", m.zmp_inside_fraction),
        ("min ZMP margin (m)", "{:.4f}", m.min_zmp_margin_m),
        ("max foot slip (m)", "{:.4f}", m.max_foot_slip_m),
        ("max tilt of a loaded foot (deg)", "{:.2f}", m.max_loaded_foot_tilt_deg),
        ("worst joint tracking RMS (rad)", "{:.4f}", m.max_tracking_rms_rad),
        ("peak motor torque (N*m)", "{:.3f}", m.peak_motor_torque_Nm),
        ("peak motor current (A)", "{:.2f}", m.peak_motor_current_A),
        ("peak motor voltage (V)", "{:.2f}", m.peak_motor_voltage_V),
        ("real-time factor", "{:.2f}", run.real_time_factor),
    ]


def report_markdown(summary, figures, config) -> str:
    """report.md of `compare_modes`' summary (each mode's Walk) and its `figures` (name -> file)."""
    s, p = summary["semi_active"], summary["powered"]
    rows = ["| | semi-active | powered |", "|---|---|---|"]
    for (label, fmt, semi), (_, _, powered) in zip(_table_rows(s), _table_rows(p)):
        rows.append(f"| {label} | {fmt.format(semi)} | {fmt.format(powered)} |")
    on = [" / ".join(str(w.metrics.motors_on_per_phase[ph]) for ph in STEP_PHASES) for w in (s, p)]
    rows.append(f"| motors on in SSP / DSP1 / DSP2 (outside the hand-over) | {on[0]} | {on[1]} |")
    table3 = ["| Walking object | C_et |", "|---|---|"] + [f"| {n} | {c} |" for n, c in TABLE_III]
    table3.append(f"| **this simulation, semi-active** ({config.motor.name}) | **{s.metrics.C_et:.2f}** |")
    table3.append(f"| this simulation, powered, no springs | {p.metrics.C_et:.2f} |")
    g = summary["gait"]
    k = summary["springs"]["stiffness_Nm_per_rad"]
    return "\n".join(
        [
            "# Semi-active vs powered walking (simulated)",
            "",
            f"Gait: method {g.get('method')}, solver {g.get('solver')}, J = {(g.get('J') or float('nan')):.4f} N^2 m^2 s, "
            f"durations SSP/DSP1/DSP2 = {', '.join(f'{d:.2f}' for d in g.get('durations_s') or [])} s; "
            f"K ankle/knee/hip = {k['ankle_pitch']:.3f}/{k['knee']:.3f}/{k['hip_pitch']:.3f} N m/rad"
            + (
                f"; frontal (3D) hip roll/ankle roll/hip yaw = {k['hip_roll']:.3f}/{k['ankle_roll']:.3f}/{k['hip_yaw']:.3f} N m/rad"
                if "frontal_design" in summary
                else ""
            )
            + ".",
            f"Steps: {s.run.steps}, model: {s.run.dim}; motor model: {config.motor.name} "
            f"(R = {config.motor.winding_resistance_ohm} ohm, k_t = {config.motor.torque_constant_Nm_per_A} N m/A, "
            f"N = {config.motor.gear_ratio}, efficiency {config.motor.gearbox_efficiency}; no regeneration).",
            "",
            f"**Electrical energy ratio semi-active / powered: {summary['electrical_ratio']:.3f}** (paper, hardware: about 0.2); "
            f"|mechanical| energy ratio: {summary['mechanical_abs_ratio']:.3f} (paper: about 1).",
            "",
            *rows,
            "",
            "## Energy per joint (the walk and its rest, as the totals above)",
            "",
            *per_joint_lines({key_mode(k): summary[k].metrics for k in MODE_KEYS}),
            "",
            *_gait3d_lines(summary.get("gait3d_evaluation")),
            "## Table III: C_et (the paper's rows, and this simulation)",
            "",
            *table3,
            "",
            *replay_lines(summary.get("replays")),
            "## Figures",
            "",
            *[f"![{name}]({path})" for name, path in figures.items()],
            "",
        ]
    )


_PAGE_LINK = re.compile(r"^\[([^\]]+)\]\(([^)\s]+\.html)\)$")  # a line that is one link to a page


def markdown_to_html(text: str) -> str:
    """A small Markdown subset (headings, tables, images, paragraphs) as standalone HTML; a line
    that is one link to an .html page (`[title](page.html)`) is the link and the page embedded
    below it (an <iframe>), at the same relative address."""
    out = [
        "<!doctype html><html><head><meta charset='utf-8'><title>biped_drake report</title>",
        "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:2px 8px}img{max-width:100%}iframe{border:1px solid #ccc}</style></head><body>",
    ]
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{html.escape(line[level:].strip())}</h{level}>")
        elif line.startswith("|"):
            out.append("<table>")
            while i < len(lines) and lines[i].startswith("|"):
                # cells split at the unescaped pipes; "\|" is a pipe inside a cell (GitHub's rule)
                cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", lines[i].strip().strip("|"))]
                if not all(set(c) <= set("-") for c in cells):
                    out.append(
                        "<tr>" + "".join(f"<td>{html.escape(c).replace('**', '')}</td>" for c in cells) + "</tr>"
                    )
                i += 1
            out.append("</table>")
            continue
        elif line.startswith("!["):
            alt, src = line[2:].split("](")
            out.append(f"<p><img alt='{html.escape(alt)}' src='{html.escape(src.rstrip(')'))}'></p>")
        elif _PAGE_LINK.match(line.strip()):
            title, src = (html.escape(g, quote=True) for g in _PAGE_LINK.match(line.strip()).groups())
            out.append(f"<p><a href='{src}'>{title}</a></p>")
            out.append(f"<iframe src='{src}' title='{title}' width='100%' height='480'></iframe>")
        elif line.strip():
            out.append(f"<p>{html.escape(line).replace('**', '')}</p>")
        i += 1
    out.append("</body></html>")
    return "\n".join(out)
