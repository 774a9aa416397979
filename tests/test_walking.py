"""Walking: motor/energy metrics on analytic cases, the gait reference, and the whole chain
(optimize from the committed warm start -> evaluator -> semi-active and powered walking)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from biped_drake.analysis.metrics import foot_slip, integrate, zmp_from_feet
from biped_drake.gait import Gait
from biped_drake.model.support import support_interval

ROOT = Path(__file__).resolve().parent.parent
WARM = ROOT / "configs" / "warm_starts" / "paper_linear.yaml"


def test_integrate_and_zmp_helpers():
    t = np.linspace(0, 2, 201)
    assert integrate(t, np.full(201, 3.0)) == pytest.approx(6.0, rel=1e-12)
    feet = np.zeros((1, 13))
    feet[0, [2, 4]] = [6.0, 0.01]  # left: 6 N at y = 0.01
    feet[0, [8, 10]] = [2.0, 0.09]  # right: 2 N at y = 0.09
    assert zmp_from_feet(feet)[0] == pytest.approx((6 * 0.01 + 2 * 0.09) / 8, rel=1e-12)
    assert support_interval([0.0, 0.08], [True, True], 0.035) == (-0.035, 0.115)
    assert support_interval([0.0, 0.08], [False, True], 0.035) == pytest.approx((0.045, 0.115))
    assert all(math.isnan(x) for x in support_interval([0.0, 0.08], [False, False], 0.035))
    xy = np.array([[0, 0], [0.001, 0], [0.5, 0], [0.5, 0.002]])
    assert foot_slip(xy, [True, True, False, True]) == pytest.approx(0.001)


def _run(*args, timeout=900):
    return subprocess.run(
        [sys.executable, "-m", "biped_drake", *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT
    )


@pytest.fixture(scope="module")
def optimized(tmp_path_factory):
    out = tmp_path_factory.mktemp("opt")
    r = _run("optimize", "--warm-start", str(WARM), "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout), out / "gait_simultaneous_linear.npz"


def test_optimized_step_is_feasible(optimized, config):
    result, path = optimized
    e = result["evaluation"]
    assert e["feasible"], e
    assert e["max_passive_torque_ratio"] <= 0.02, f"passive torque {e['max_passive_torque_ratio']:.4f} of the peak"
    assert e["min_clearance_m"] > 0 and e["max_friction_ratio"] <= config.foot.mu_static
    assert e["min_zmp_margin_m"] >= 0 and e["periodicity_error"] <= 1e-6
    assert abs(e["J"] - result["J_optimizer"]) <= 0.01 * result["J_optimizer"], "evaluator J vs optimizer J"
    gait = Gait.load(path)
    assert gait.info["feasible"] and len(gait.info["parameters"]) == 48


def test_gait_reference_mirrors_odd_steps(optimized):
    from biped_drake.gait import JOINT_ORDER
    from biped_drake.sim.reference import GaitSampler

    gait = Gait.load(optimized[1])
    ref = GaitSampler(gait, list(JOINT_ORDER), num_steps=3, mode="semi-active")
    T = gait.step_duration
    for tau in (0.1, 0.7 * T):
        q0, v0, f0 = ref.sample(tau)
        q1, v1, f1 = ref.sample(T + tau)
        assert np.allclose(q1, np.r_[q0[3:], q0[:3]]) and np.allclose(f1, np.r_[f0[3:], f0[:3]]), f"t = {tau}"
    q_end, v_end, _ = ref.sample(10 * T)
    assert np.allclose(v_end, 0.0)


def test_semi_active_and_powered_walk(optimized, config):
    path = optimized[1]
    r = _run("simulate", "--gait", str(path), "--mode", "semi-active", "--steps", "2", "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    m = json.loads(r.stdout)
    for key in (
        "mode",
        "steps_completed",
        "fell",
        "distance_m",
        "speed_m_s",
        "electrical_energy_J",
        "mechanical_positive_work_J",
        "mechanical_abs_energy_J",
        "C_et",
        "zmp_inside_fraction",
        "min_zmp_margin_m",
        "max_foot_slip_m",
        "per_joint",
        "real_time_factor",
    ):
        assert key in m, key
    advance = config.timing.pelvis_advance_m  # m per step
    assert not m["fell"] and m["steps_completed"] == 2
    assert m["distance_m"] >= 1.8 * advance, f"pelvis travelled {m['distance_m']:.4f} m in 2 steps"
    assert m["zmp_inside_fraction"] == 1.0, f"ZMP left the support polygon (min margin {m['min_zmp_margin_m']})"
    assert m["electrical_energy_J"] > 0 and m["C_et"] > 0
    r = _run("simulate", "--gait", str(path), "--mode", "powered", "--steps", "1", "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    p = json.loads(r.stdout)
    assert not p["fell"] and p["distance_m"] >= 0.9 * advance, f"powered walking travelled {p['distance_m']:.4f} m"


def test_compare_writes_report(optimized, tmp_path):
    r = _run("compare", "--gait", str(optimized[1]), "--steps", "1", "--out", str(tmp_path / "cmp"), "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    s = json.loads(r.stdout)
    assert set(s) >= {"semi_active", "powered", "electrical_ratio"}
    for mode in ("semi_active", "powered"):
        assert len(s[mode]["per_joint"]) == 6, f"{mode}: per_joint {s[mode]['per_joint']}"
    assert s["electrical_ratio"] == pytest.approx(
        s["semi_active"]["electrical_energy_J"] / s["powered"]["electrical_energy_J"], rel=1e-12
    )
    for name in (
        "report.md",
        "report.html",
        "metrics.json",
        "power.png",
        "per_joint_energy.png",
        "zmp.png",
        "stick_figures.png",
        "tracking.png",
        "spring_torques.png",
    ):
        assert (tmp_path / "cmp" / name).is_file(), name
    assert "Table III" in (tmp_path / "cmp" / "report.md").read_text()
    # without --html: no replay, no visualizer; the walks' progress on stderr, stdout the JSON alone
    assert "replays" not in s and not list((tmp_path / "cmp").glob("replay_*"))
    assert "<iframe" not in (tmp_path / "cmp" / "report.html").read_text()
    assert "s simulated" in r.stderr


def test_a_fall_ends_with_exit_4_naming_step_and_phase(optimized, tmp_path):
    bad = tmp_path / "high.yaml"
    bad.write_text("simulation:\n  fall_pelvis_height_m: 0.3\n")  # the pelvis is at 0.19 m: "fallen" at once
    r = _run("simulate", "--config", str(bad), "--gait", str(optimized[1]), "--steps", "2", "--json")
    assert r.returncode == 4, r.stderr
    m = json.loads(r.stdout)
    assert m["fell"] and m["fall"]["step"] == 0 and m["fall"]["phase"] == "SSP"
    assert "fell in step 0 (SSP)" in r.stderr


def test_bad_gait_file_is_a_clear_error(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a gait")
    r = _run("simulate", "--gait", str(junk), "--steps", "1")
    assert r.returncode == 2 and "not a readable gait file" in r.stderr and r.stderr.count("\n") == 1


def test_foot_contacts_time_without_contact(config, postures):
    """FootContacts' discrete state: feet held 5 cm above the floor never touch (the time without
    contact grows with the clock); feet standing on it touch at every update."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from biped_drake.model.plant import AddBipedMultibody
    from biped_drake.model.postures import posture_to_q
    from biped_drake.model.spring_sizing import resolve_spring_set
    from biped_drake.sim.contacts import FootContacts

    for lift, expect_off in ((0.05, True), (0.0, False)):
        builder = DiagramBuilder()
        h = AddBipedMultibody(builder, config, dim="sagittal", springs="linear", spring_set=resolve_spring_set(config))
        contacts = builder.AddSystem(FootContacts(h.plant, h.model))
        builder.Connect(h.plant.get_contact_results_output_port(), contacts.get_input_port(0))
        diagram = builder.Build()
        sim = Simulator(diagram)
        pc = h.plant.GetMyContextFromRoot(sim.get_mutable_context())
        q = posture_to_q(h, postures.by_index[1])
        q[1] += lift  # pelvis z (planar joint y coordinate)
        h.plant.SetPositions(pc, q)
        h.plant.get_actuation_input_port().FixValue(pc, np.zeros(h.num_actuators))
        sim.AdvanceTo(0.02)
        off = contacts.GetOutputPort("time_without_contact").Eval(contacts.GetMyContextFromRoot(sim.get_context()))
        if expect_off:
            assert np.all(off >= 0.019), f"feet {lift} m up: time without contact {off}"
        else:
            assert np.all(off <= 0.0011), f"feet on the floor: time without contact {off}"


@pytest.mark.parametrize("dim", ["sagittal", "3d"])
def test_fall_detector_reads_the_pelvis_pose_from_the_state(config, postures, dim):
    """FallDetector's pelvis height and sideways tilt from the state equal the plant's pose of the
    pelvis to rounding, far inside the margins at which it reads the pose itself."""
    from biped_drake.config import GaitTiming
    from biped_drake.model.plant import make_biped_plant
    from biped_drake.model.postures import posture_to_q
    from biped_drake.sim.falls import _NEAR_DEG, _NEAR_M, FallDetector

    h = make_biped_plant(config, dim=dim, springs="none")
    plant = h.plant
    detector = FallDetector(plant, h.model, GaitTiming(), num_steps=1, config=config)
    context = plant.CreateDefaultContext()
    pelvis = plant.GetBodyByName("pelvis", h.model)
    rng = np.random.default_rng(0)
    q0 = posture_to_q(h, postures.by_index[1])
    for _ in range(20):
        q = q0 + rng.normal(0.0, 0.3, q0.size)
        plant.SetPositions(context, q)
        X = plant.EvalBodyPoseInWorld(context, pelvis)
        x = np.concatenate([plant.GetPositions(context), np.zeros(plant.num_velocities())])
        z, roll = detector.pelvis_from_state(x)
        rise = X.rotation().matrix()[2, 0]
        assert abs(z - X.translation()[2]) < 1e-3 * _NEAR_M
        assert abs(roll - np.degrees(np.arcsin(np.clip(rise, -1, 1)))) < 1e-3 * _NEAR_DEG


def test_the_walks_python_systems_skip_the_witness_lookup(config, warm_gait):
    """Every Python System of a walk's diagram is a `PyLeafSystem` (pybind11 knows it has no witness
    functions: the simulator's query at every step stays in C++), and the diagram has none."""
    from pydrake.systems.framework import Diagram

    from biped_drake.model.leaf import PyLeafSystem
    from biped_drake.sim.walking import simulate_walking

    _, _, bd = simulate_walking(warm_gait, config, steps=1, rest_s=0.0, log_period_s=0.05)

    def leaves(diagram):
        for system in diagram.GetSystems():
            yield from leaves(system) if isinstance(system, Diagram) else [system]

    python = [s for s in leaves(bd.diagram) if type(s).__module__.startswith("biped_drake")]
    assert python and all(isinstance(s, PyLeafSystem) for s in python), [type(s) for s in python]
    assert bd.diagram.GetWitnessFunctions(bd.diagram.CreateDefaultContext()) == []


def test_report_html_keeps_a_pipe_inside_a_cell():
    """A table cell with an escaped pipe ("\\|", as the |mechanical power| row has) stays one cell
    in report.html: every row has as many cells as the header."""
    from biped_drake.analysis.report import markdown_to_html

    text = "| | semi-active | powered |\n|---|---|---|\n| integral of \\|mechanical power\\| (J) | 4.8 | 3.8 |\n"
    rows = markdown_to_html(text).split("<table>")[1].split("</table>")[0].strip().splitlines()
    assert [r.count("<td>") for r in rows] == [3, 3], rows
    assert "<td>integral of |mechanical power| (J)</td>" in rows[1], rows[1]


def test_report_html_embeds_a_linked_page():
    """A line that is one link to an .html page is the link and the page in an <iframe>, by the
    same relative path (the report folder can be moved); images and other links stay as they were."""
    from biped_drake.analysis.report import markdown_to_html, replay_lines

    lines = replay_lines({"semi_active": "replay_semi_active.html", "powered": "replay_powered.html"})
    page = markdown_to_html("\n".join(lines + ["![power](power.png)", "", "see [the paper](paper.md)"]))
    for name, title in (("replay_semi_active.html", "semi-active walk"), ("replay_powered.html", "powered walk")):
        assert f"<p><a href='{name}'>{title}</a></p>" in page
        assert f"<iframe src='{name}' title='{title}'" in page
    assert page.count("<iframe") == 2 and "<img alt='power' src='power.png'>" in page
    assert replay_lines(None) == []


def test_a_walk_run_is_its_facts_in_the_metrics_order(config):
    """`WalkRun.to_json` lists the facts as the walk's metrics (and so metrics.json) hold them:
    the timing left out, `fall` only when it fell, the steps completed those before the fall."""
    from biped_drake.sim.walking import Fall, WalkRun

    walked = WalkRun("powered", "3d", 4, config.timing, 2.5, 2.6, 6.5)
    assert not walked.fell and walked.steps_completed == 4
    facts = ["mode", "dim", "steps", "fell", "real_time_factor", "wall_time_s", "simulated_s", "steps_completed"]
    assert list(walked.to_json()) == facts
    fell = WalkRun("semi-active", "sagittal", 4, config.timing, 2.0, 1.0, 2.0, Fall(1.845, 1, "SSP", "pelvis low"))
    assert fell.fell and fell.steps_completed == 1
    assert fell.to_json()["fall"] == {"t": 1.845, "step": 1, "phase": "SSP", "reason": "pelvis low"}
    assert list(fell.to_json()) == [*facts, "fall"]
    assert json.loads(json.dumps(fell.to_json())) == fell.to_json()


def test_a_walk_run_is_read_back_from_its_json(config):
    """`WalkRun.from_json` (with the timing its JSON leaves out) and `Fall.from_json` invert
    their to_json(), a fall or none."""
    from biped_drake.sim.walking import Fall, WalkRun

    fall = Fall(1.845, 1, "SSP", "pelvis low")
    assert Fall.from_json(fall.to_json()) == fall
    for run in (
        WalkRun("powered", "3d", 4, config.timing, 2.5, 2.6, 6.5),
        WalkRun("semi-active", "sagittal", 4, config.timing, 2.0, 1.0, 2.0, fall),
    ):
        data = run.to_json()
        assert WalkRun.from_json(data, config.timing) == run
        assert WalkRun.from_json(data, config.timing).to_json() == data


@pytest.mark.parametrize("dim", ["sagittal", "3d"])
def test_a_walk_is_its_metrics_then_its_facts_and_is_read_back(config, dim, made_up_walk_metrics):
    """`Walk.to_json` is the metrics' JSON updated with the run's (mode, dim and steps in the
    metrics' place, the facts after them, `fall` last); `Walk.from_json` (the timing given) reads
    back its metrics and facts, from the JSON and from the file `gait.to_plain` makes of it."""
    import json

    from biped_drake.analysis.walk import Walk
    from biped_drake.gait import to_plain
    from biped_drake.sim.walking import Fall, WalkRun

    metrics = made_up_walk_metrics(dim, steps=4)
    run = WalkRun("semi-active", dim, 4, config.timing, 2.0, 1.0, 2.0, Fall(1.845, 1, "SSP", "pelvis low"))
    walk = Walk(metrics, run, log=None, diagram=None)
    data = walk.to_json()
    facts = ["fell", "real_time_factor", "wall_time_s", "simulated_s", "steps_completed", "fall"]
    assert list(data) == [*metrics.to_json(), *facts]
    assert data == metrics.to_json() | run.to_json()
    assert Walk.from_json(data, config.timing) == walk
    assert Walk.from_json(data, config.timing).to_json() == data
    file = json.loads(json.dumps(to_plain(data)))
    assert Walk.from_json(file, config.timing) == walk
