"""The report and its replays in a real browser: Debian's headless Chromium (`make browser`
installs it), driven by Playwright. A 1-step `compare --html` on the committed warm start's
gait, sagittal and 3D; report.html and each replay opened from disk (file://, as a person
double-clicks them): every <img> loaded, each Meshcat page's scene holds the robot's bodies, the
contact forces and an animation, no error on the console. The check itself fails on pages
broken by hand.

Without the browser the tests skip, saying why; with CI=true they fail instead."""

from __future__ import annotations

import dataclasses as dc
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = Path("/usr/bin/chromium")
# a closed network: nothing that reaches out (refused connections would be console noise)
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
# what a replay's scene must hold: the robot's bodies with visuals, and the contact force arrows
SCENE = tuple(f"{leg}_{part}" for leg in ("left", "right") for part in ("thigh", "shank", "foot")) + (
    "pelvis",
    "contact_forces",
)
SCENE_PATHS_JS = """() => {
  const paths = [];
  const walk = (node, path) => {
    paths.push(path);
    for (const [name, child] of Object.entries(node.children || {})) walk(child, path + '/' + name);
  };
  walk(viewer.scene_tree, '');
  return paths;
}"""
BROKEN_IMAGES_JS = """() => [...document.images]
  .filter(i => !(i.complete && i.naturalWidth > 0))
  .map(i => i.getAttribute('src'))"""


def _unavailable(reason: str):
    if os.environ.get("CI") == "true":
        pytest.fail(f"browser test: {reason} (CI=true: a failure, not a skip)", pytrace=False)
    pytest.skip(f"browser test: {reason}")


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """A headless Chromium (Debian's) with a fresh, empty profile, as a Playwright context."""
    if not CHROMIUM.is_file():
        _unavailable(f"no {CHROMIUM} (`make browser` installs Debian's chromium with apt)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("no playwright (the test extras: pip install -e .[test])")
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as p:
        try:
            context = p.chromium.launch_persistent_context(
                str(profile), executable_path=str(CHROMIUM), headless=True, args=FLAGS, timeout=30_000
            )
        except Exception as e:  # playwright's own error types: any failure to start is "no browser"
            _unavailable(f"{CHROMIUM} did not start: {str(e).strip().splitlines()[0]}")
        yield context
        context.close()


@dc.dataclass
class PageCheck:
    problems: list  # what a person would find wrong, one line each
    images: int  # <img> elements that loaded
    scenes: int  # Meshcat pages (the page or its frames) checked


def check_page(context, path: Path, scene=SCENE, wait_ms: int = 10_000) -> PageCheck:
    """Open `path` (file://) in `context` and list its problems: an <img> not loaded (naturalWidth
    0), in the page or any of its frames; in each frame that is a Meshcat page, a `scene` name no
    scene-tree path contains, or no animation; an error on the console (any frame's) or an
    uncaught exception."""
    page = context.new_page()
    errors = []
    page.on("console", lambda m: errors.append(f"console error: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"uncaught: {e}"))
    try:
        page.goto(path.resolve().as_uri(), wait_until="load", timeout=wait_ms)
        problems, images, scenes = [], 0, 0
        for frame in page.frames:
            name = Path(frame.url).name
            broken = frame.evaluate(BROKEN_IMAGES_JS)
            problems += [f"{name}: image not loaded: {src}" for src in broken]
            images += frame.evaluate("document.images.length") - len(broken)
            if not frame.evaluate("typeof viewer !== 'undefined' && !!viewer.scene_tree"):
                continue
            scenes += 1
            paths = frame.evaluate(SCENE_PATHS_JS)
            problems += [f"{name}: no '{n}' in the Meshcat scene" for n in scene if not any(n in p for p in paths)]
            if not frame.evaluate("viewer.animator && viewer.animator.duration > 0"):
                problems.append(f"{name}: no animation")
        page.wait_for_timeout(200)  # late console messages (the animation's first frames)
        return PageCheck(problems + errors, images, scenes)
    finally:
        page.close()


@pytest.fixture(scope="module")
def reports(browser, warm_gait, default_gait3d, tmp_path_factory):
    """Report folders of a 1-step `compare --html`, sagittal and 3D (the sway builder's 3D gait:
    the reports are under test here, not the frontal design), both run at once (the browser
    first: without it nothing is built)."""
    root = tmp_path_factory.mktemp("reports")
    gait, _ = warm_gait.save(root / "gait")
    gait3d, _ = default_gait3d.save(root / "gait3d", warm_gait)
    runs = {}
    for dim in ("sagittal", "3d"):
        given = ["--gait3d", str(gait3d)] if dim == "3d" else []
        with open(root / f"{dim}.stderr", "w") as stderr:  # a file: the bar's lines never fill a pipe
            runs[dim] = subprocess.Popen(
                [sys.executable, "-m", "biped_drake", "compare", "--gait", str(gait), "--dim", dim, "--steps", "1"]
                + given
                + ["--out", str(root / dim), "--html", "--json"],
                stdout=subprocess.PIPE,
                stderr=stderr,
                text=True,
                cwd=ROOT,
            )
    folders = {}
    for dim, run in runs.items():
        stdout, _ = run.communicate(timeout=600)
        assert run.returncode == 0, (root / f"{dim}.stderr").read_text()[-2000:]
        folders[dim] = (root / dim, json.loads(stdout))  # stdout is the JSON alone: the bar is on stderr
    return folders


@pytest.mark.parametrize("dim", ["sagittal", "3d"])
def test_report_and_replays_in_the_browser(browser, reports, dim):
    """report.html with its figures and both replays (its frames); the sagittal semi-active replay
    opened on its own too."""
    folder, summary = reports[dim]
    assert summary["replays"] == {"semi_active": "replay_semi_active.html", "powered": "replay_powered.html"}
    assert all(f"]({page})" in (folder / "report.md").read_text() for page in summary["replays"].values())
    report = check_page(browser, folder / "report.html")
    figures = len(list(folder.glob("*.png")))
    assert figures >= 5 and report.images == figures, (report, figures)
    assert report.scenes == 2, report  # both replays embedded
    assert report.problems == [], report.problems
    if dim == "sagittal":
        replay = check_page(browser, folder / summary["replays"]["semi_active"])
        assert replay.scenes == 1 and replay.problems == [], replay.problems


def test_the_check_finds_a_deleted_image(browser, reports, tmp_path):
    """The planted break: one figure deleted from a copy of the report folder."""
    folder = shutil.copytree(reports["sagittal"][0], tmp_path / "report")
    (folder / "power.png").unlink()
    check = check_page(browser, folder / "report.html")
    assert any("image not loaded: power.png" in p for p in check.problems), check.problems
    assert any(p.startswith("console error:") for p in check.problems), check.problems


def test_the_check_finds_a_broken_page(browser, reports, tmp_path):
    """A hand-broken page (an img with no file behind it, a script error) and a replay asked for
    a body it does not have."""
    page = tmp_path / "broken.html"
    page.write_text(
        "<!doctype html><html><body><img src='nowhere.png'><script>no_such_function()</script></body></html>"
    )
    check = check_page(browser, page)
    assert any("image not loaded: nowhere.png" in p for p in check.problems), check.problems
    assert any(p.startswith("uncaught:") and "no_such_function" in p for p in check.problems), check.problems
    replay = reports["sagittal"][0] / "replay_powered.html"
    check = check_page(browser, replay, scene=("pelvis", "no_such_link"))
    assert check.problems == ["replay_powered.html: no 'no_such_link' in the Meshcat scene"], check.problems
