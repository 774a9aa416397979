"""Design-space sweeps on Dask (`biped-drake sweep SPEC.yaml --out DIR`): any config field on a
grid, each point optimize -> compare, resumable, with maps of energy and feasibility.

SPEC (YAML):
  base: ../configs/paper.yaml      # the config every point starts from, relative to the spec
  combine: grid                    # grid: every combination of the axes | zip: the axes side by side
  axes:                            # name -> {dotted config field: [values]}; an axis's fields are zipped
    ssp_s: {timing.t3_s: [0.5, 0.75], timing.t4_s: [1.0, 1.25], timing.t5_s: [1.5, 1.75]}
  stages: [optimize, compare]      # or [compare] with `gait: FILE` (the Gait every point walks);
                                   # robustness too: each point's Monte Carlo (analysis.robustness)
  steps: 10                        # steps per walk
  robustness: {samples: 10, perturb: 0.1, seed: 0, steps: 20, modes: [semi-active, powered]}
Every point's config is resolved and validated before any work: a bad field or value is a
`SweepError` naming it. A point is keyed by the hash of its resolved config, stages and steps;
its artifacts live in DIR/points/<key>/ (row.json last, atomically), so a rerun skips finished
points and a killed sweep loses only the points that had not finished. A failing point is a row
with its error. The table is DIR/sweep.parquet and DIR/sweep.csv, one row per point, in the
spec's order.
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import hashlib
import io
import itertools
import json
import math
import os
import tempfile
import time
import traceback
from pathlib import Path

import yaml

from biped_drake.analysis.sweep_plots import sweep_figures
from biped_drake.choices import MODES, PITCH_JOINTS
from biped_drake.config import ConfigError, config_from_yaml, dump_config, load_config
from biped_drake.io import write_atomic, write_json

STAGES = ("optimize", "compare", "robustness")
ROBUSTNESS = {"samples": 10, "perturb": 0.1, "seed": 0, "steps": 20, "modes": list(MODES)}
COMBINE = ("grid", "zip")
SINGLE_THREAD_ENV = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMBA_NUM_THREADS": "1",
}  # one core per worker: the sweep's parallelism is its points


class SweepError(ValueError):
    """The spec is malformed, or one of its points asks for a config that cannot be; the message
    names the spec field or the config field."""


@dc.dataclass(frozen=True)
class Point:
    index: int
    axes: dict  # axis name -> index into its values
    overrides: dict  # dotted config field -> value
    config_yaml: str  # the resolved config, canonical YAML
    key: str  # hash of config, stages and steps: DIR/points/<key>/


@dc.dataclass
class SweepSpec:
    path: Path
    base: Path
    axes: dict  # name -> {field: [values]}
    combine: str = "grid"
    stages: tuple = STAGES
    steps: int = 10
    gait: Path | None = None
    robustness: dict = dc.field(default_factory=lambda: dict(ROBUSTNESS))

    def axis_values(self, name: str) -> list:
        """The tick labels of axis `name`: its first field's values."""
        return next(iter(self.axes[name].values()))


def load_spec(path) -> SweepSpec:
    """Read and check a sweep spec (module docstring); SweepError names the bad field."""
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise SweepError(f"{path}: spec file not found") from None
    except (yaml.YAMLError, UnicodeDecodeError) as e:
        raise SweepError(f"{path}: not YAML ({str(e).splitlines()[0]})") from None
    if not isinstance(raw, dict):
        raise SweepError(f"{path}: a sweep spec is a mapping (base, axes, stages, steps)")
    known = {"base", "axes", "combine", "stages", "steps", "gait", "robustness"}
    for key in raw:
        if key not in known:
            raise SweepError(f"{path}: {key}: unknown field (known: {', '.join(sorted(known))})")
    if "base" not in raw or "axes" not in raw:
        raise SweepError(f"{path}: needs base (a config) and axes")
    base = (path.parent / str(raw["base"])).resolve()
    if not base.is_file():
        raise SweepError(f"{path}: base: {raw['base']} not found")
    axes = raw["axes"]
    if not isinstance(axes, dict) or not axes:
        raise SweepError(f"{path}: axes: a mapping of axis name -> {{config field: [values]}}")
    for name, fields in axes.items():
        if not isinstance(fields, dict) or not fields:
            raise SweepError(f"{path}: axes.{name}: a mapping of dotted config field -> list of values")
        lengths = set()
        for field, values in fields.items():
            if not isinstance(values, list) or not values:
                raise SweepError(f"{path}: axes.{name}.{field}: a non-empty list of values")
            lengths.add(len(values))
        if len(lengths) > 1:
            raise SweepError(
                f"{path}: axes.{name}: its fields are zipped, so their lists need one length (got {sorted(lengths)})"
            )
    combine = raw.get("combine", "grid")
    if combine not in COMBINE:
        raise SweepError(f"{path}: combine = {combine!r}: must be one of {', '.join(COMBINE)}")
    if combine == "zip" and len({len(next(iter(f.values()))) for f in axes.values()}) > 1:
        raise SweepError(f"{path}: combine: zip needs axes of one length")
    gait = (path.parent / str(raw["gait"])).resolve() if raw.get("gait") else None
    stages = tuple(raw.get("stages", ["compare"] if gait else list(STAGES)))
    if not stages or any(s not in STAGES for s in stages) or list(stages) != [s for s in STAGES if s in stages]:
        raise SweepError(f"{path}: stages = {list(stages)}: an ordered subset of {', '.join(STAGES)}")
    if "optimize" not in stages and gait is None:
        raise SweepError(f"{path}: stages without optimize need gait: FILE (the Gait each point walks)")
    if "optimize" in stages and gait is not None:
        raise SweepError(f"{path}: gait: is for stages without optimize; optimize makes each point's own")
    if gait is not None and not gait.is_file():
        raise SweepError(f"{path}: gait: {raw['gait']} not found")
    steps = raw.get("steps", 10)
    if not isinstance(steps, int) or isinstance(steps, bool) or steps < 1:
        raise SweepError(f"{path}: steps = {steps!r}: an integer >= 1")
    robustness = _robustness_options(path, raw.get("robustness", {}))
    return SweepSpec(
        path=path, base=base, axes=axes, combine=combine, stages=stages, steps=steps, gait=gait, robustness=robustness
    )


def _robustness_options(path, raw) -> dict:
    if not isinstance(raw, dict):
        raise SweepError(f"{path}: robustness: a mapping ({', '.join(ROBUSTNESS)})")
    for key in raw:
        if key not in ROBUSTNESS:
            raise SweepError(f"{path}: robustness.{key}: unknown field (known: {', '.join(ROBUSTNESS)})")
    options = dict(ROBUSTNESS) | raw
    for key in ("samples", "steps"):
        v = options[key]
        if not isinstance(v, int) or isinstance(v, bool) or v < 1:
            raise SweepError(f"{path}: robustness.{key} = {v!r}: an integer >= 1")
    if not isinstance(options["seed"], int) or isinstance(options["seed"], bool):
        raise SweepError(f"{path}: robustness.seed = {options['seed']!r}: an integer")
    v = options["perturb"]
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not 0 < v < 1:
        raise SweepError(f"{path}: robustness.perturb = {v!r}: a fraction in (0, 1)")
    modes = options["modes"]
    if not isinstance(modes, list) or not modes or any(m not in MODES for m in modes):
        raise SweepError(f"{path}: robustness.modes = {modes!r}: a list of {', '.join(MODES)}")
    return options


def _set_field(tree: dict, field: str, value, source: str) -> None:
    node = tree
    parts = field.split(".")
    for i, part in enumerate(parts[:-1]):
        if not isinstance(node, dict) or part not in node:
            raise SweepError(f"{source}: axes: {field}: no config field {'.'.join(parts[: i + 1])}")
        node = node[part]
    if not isinstance(node, dict) or parts[-1] not in node:
        raise SweepError(f"{source}: axes: {field}: no such config field")
    node[parts[-1]] = value


def points(spec: SweepSpec) -> list[Point]:
    """Every point of the spec, its config resolved and validated (SweepError on the first bad one)."""
    base = load_config(spec.base)
    base_tree = yaml.safe_load(dump_config(base))
    names = list(spec.axes)
    sizes = [len(next(iter(spec.axes[n].values()))) for n in names]
    combos = (
        itertools.product(*[range(s) for s in sizes])
        if spec.combine == "grid"
        else [tuple([i] * len(names)) for i in range(sizes[0])]
    )
    out = []
    gait_hash = hashlib.sha256(spec.gait.read_bytes()).hexdigest() if spec.gait else ""
    for index, combo in enumerate(combos):
        tree = yaml.safe_load(yaml.safe_dump(base_tree))
        overrides = {}
        for name, i in zip(names, combo):
            for field, values in spec.axes[name].items():
                _set_field(tree, field, values[i], str(spec.path))
                overrides[field] = values[i]
        text = yaml.safe_dump(tree, sort_keys=False)
        try:
            config = config_from_yaml(text, source=f"{spec.path} point {index} ({_label(overrides)})")
        except ConfigError as e:
            raise SweepError(str(e)) from None
        canonical = dump_config(config)
        identity = [canonical, list(spec.stages), spec.steps, gait_hash]
        if "robustness" in spec.stages:  # keys of sweeps without it stay what they were
            identity.append(spec.robustness)
        key = hashlib.sha256(json.dumps(identity).encode()).hexdigest()[:16]
        out.append(Point(index, dict(zip(names, combo)), overrides, canonical, key))
    return out


@dc.dataclass(frozen=True)
class SweepRow:
    """One point's numbers (`run_point`). A field is None where its stage did not run, or the point
    failed before it; to_json() leaves those out."""

    J: float | None = None  # int |u|^2 dt of the step, by the evaluator (N^2*m^2*s)
    feasible: bool | None = None  # the evaluator passes the step, semi-active and powered
    first_failing_check: str | None = None  # "" when feasible
    ssp_s: float | None = None  # the phases' durations (s)
    dsp1_s: float | None = None
    dsp2_s: float | None = None
    K_Nm_per_rad: dict | None = None  # pitch joint kind -> its spring's stiffness (N*m/rad)
    E_semi_J_per_step: float | None = None  # the supply's energy per step, semi-active walk
    E_powered_J_per_step: float | None = None
    ratio: float | None = None  # of the two energies above
    C_et_semi: float | None = None  # electrical cost of transport
    C_et_powered: float | None = None
    distance_semi_m: float | None = None  # the pelvis's advance
    distance_powered_m: float | None = None
    fell: bool | None = None  # either walk fell
    fall: str | None = None  # where and why, per mode that fell ("" when none)
    survival_semi: float | None = None  # share of the Monte Carlo's samples that walked
    survival_powered: float | None = None
    error: str | None = None  # the point's failure
    wall_time_s: float | None = None  # the point's time (s)

    def to_json(self) -> dict:
        """The row as DIR/points/<key>/row.json holds it (before its overrides): the fields set,
        in their order, the stiffnesses as K_<joint kind>_Nm_per_rad."""
        out = {}
        for f in dc.fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            if f.name == "K_Nm_per_rad":
                out |= {f"K_{kind}_Nm_per_rad": k for kind, k in value.items()}
            else:
                out[f.name] = value
        return out

    @classmethod
    def from_json(cls, data: dict) -> SweepRow:
        """The row from its to_json() (row.json without its overrides); TypeError on a key that is
        no field of the row."""
        fields = dict(data)
        stiffness = {
            key.removeprefix("K_").removesuffix("_Nm_per_rad"): fields.pop(key)
            for key in list(fields)
            if key.startswith("K_") and key.endswith("_Nm_per_rad")
        }
        return cls(**fields, K_Nm_per_rad=stiffness or None)


def _label(overrides: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in overrides.items())


def _designed_step(config, tmp: Path):
    """The optimize stage: the optimal step from the default guess, the row's J and verdict (both
    modes), and the Gait's files as {name: bytes}. StepOptimizationError if none is found."""
    from biped_drake.design import optimize
    from biped_drake.design.optimizer.solution import solution_gait
    from biped_drake.design.optimizer.step_models import StepModels

    models = StepModels(config)
    sol = optimize(config, method="simultaneous", models=models, log=lambda m: None)
    gait = solution_gait(sol, models)
    ev, evp = gait.info["evaluation"], gait.info["evaluation_powered"]
    fields = {
        "J": float(ev["J"]),
        "feasible": bool(ev["feasible"] and evp["feasible"]),
        "first_failing_check": ev["first_failing_check"] or evp["first_failing_check"] or "",
    }
    npz, yml = gait.save(tmp / "gait")
    return gait, fields, {p.name: p.read_bytes() for p in (npz, yml)}


def _given_step(gait_bytes: bytes, tmp: Path):
    """The sweep's own Gait (its .npz bytes) and the row's J and verdict as the file records them."""
    from biped_drake.gait import Gait

    path = tmp / "gait.npz"
    path.write_bytes(gait_bytes)
    gait = Gait.load(path)
    fields = {
        "J": float(gait.info.get("J", math.nan)),
        "feasible": bool(gait.info.get("feasible", True)),
        "first_failing_check": "",
    }
    return gait, fields


def _compare_stage(gait, config, steps: int) -> tuple[dict, bytes]:
    """The compare stage: both modes walked `steps` steps; the row's energies per step (J), ratio,
    C_et, distances (m) and falls, and walks.json."""
    from biped_drake.analysis.walk import run_walking
    from biped_drake.gait import to_plain

    walks = {mode: run_walking(gait, config, mode=mode, steps=steps) for mode in MODES}
    semi, powered = walks["semi-active"].metrics, walks["powered"].metrics
    fields = {
        "E_semi_J_per_step": semi.electrical_energy_J / steps,
        "E_powered_J_per_step": powered.electrical_energy_J / steps,
        "ratio": semi.electrical_energy_J / powered.electrical_energy_J,
        "C_et_semi": semi.C_et,
        "C_et_powered": powered.C_et,
        "distance_semi_m": semi.distance_m,
        "distance_powered_m": powered.distance_m,
        "fell": bool(walks["semi-active"].run.fell or walks["powered"].run.fell),
        "fall": "; ".join(
            f"{m}: step {w.run.fall.step} {w.run.fall.phase}: {w.run.fall.reason}"
            for m, w in walks.items()
            if w.run.fell
        ),
    }
    return fields, json.dumps({m: to_plain(w.to_json()) for m, w in walks.items()}, indent=1).encode()


def _robustness_stage(gait, config, robustness: dict | None) -> tuple[dict, bytes]:
    """The robustness stage: the Monte Carlo of ROBUSTNESS updated with `robustness`, its samples in
    turn; each mode's survival (fraction) and robustness.json."""
    from biped_drake.analysis.robustness import run_sample

    o = dict(ROBUSTNESS) | (robustness or {})
    samples = [
        r
        for i in range(o["samples"])
        for r in run_sample(
            gait,
            config,
            index=i,
            seed=o["seed"],
            fraction=o["perturb"],
            dim="sagittal",
            modes=tuple(o["modes"]),
            steps=o["steps"],
        )
    ]
    fields = {}
    for mode, column in (("semi-active", "survival_semi"), ("powered", "survival_powered")):
        mine = [r["survived"] for r in samples if r["mode"] == mode]
        if mine:
            fields[column] = sum(mine) / len(mine)
    return fields, json.dumps({"options": o, "rows": samples}, indent=1).encode()


def run_point(
    config_yaml: str, stages: tuple, steps: int, gait_bytes: bytes | None = None, robustness: dict | None = None
) -> tuple[SweepRow, dict]:
    """One point: optimize (from the default guess), compare (sagittal, both modes) and/or
    robustness (the Monte Carlo of `robustness` options, its samples in turn: the sweep's
    parallelism is its points). Returns (SweepRow, files): the row's numbers, and the artifacts as
    {name: bytes}. Never raises: a failure is a row with `error`."""
    for name, value in SINGLE_THREAD_ENV.items():
        os.environ.setdefault(name, value)
    start = time.perf_counter()
    row, files = {}, {}  # row: SweepRow's fields, as the stages give them
    try:
        config = config_from_yaml(config_yaml, source="sweep point")
        with tempfile.TemporaryDirectory() as tmp:
            if "optimize" in stages:
                from biped_drake.design.optimizer.step_models import StepOptimizationError

                try:
                    gait, fields, files = _designed_step(config, Path(tmp))
                except StepOptimizationError as e:
                    return SweepRow(
                        error=f"optimize: {str(e).splitlines()[0]}", wall_time_s=time.perf_counter() - start
                    ), {}
            else:
                gait, fields = _given_step(gait_bytes, Path(tmp))
            row.update(fields)
        d = gait.info.get("durations_s") or [math.nan] * 3
        row.update({"ssp_s": float(d[0]), "dsp1_s": float(d[1]), "dsp2_s": float(d[2])})
        row["K_Nm_per_rad"] = {j: float(gait.springs.stiffness[j]) for j in PITCH_JOINTS}
        if "compare" in stages:
            fields, files["walks.json"] = _compare_stage(gait, config, steps)
            row.update(fields)
        if "robustness" in stages:
            fields, files["robustness.json"] = _robustness_stage(gait, config, robustness)
            row.update(fields)
    except Exception as e:  # a point's failure is its row, never the sweep's
        row["error"] = f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"
        files["traceback.txt"] = traceback.format_exc().encode()
    row["wall_time_s"] = time.perf_counter() - start
    return SweepRow(**row), files


NUMBERS = (
    "ssp_s",
    "dsp1_s",
    "dsp2_s",
    "J",
    "K_ankle_pitch_Nm_per_rad",
    "K_knee_Nm_per_rad",
    "K_hip_pitch_Nm_per_rad",
    "E_semi_J_per_step",
    "E_powered_J_per_step",
    "ratio",
    "C_et_semi",
    "C_et_powered",
    "distance_semi_m",
    "distance_powered_m",
    "survival_semi",
    "survival_powered",
)


def _table(spec: SweepSpec, pts: list[Point], rows: dict):
    import pandas as pd

    records = []
    for p in pts:
        r = rows.get(p.key, SweepRow())
        numbers = r.to_json()  # the stiffnesses by their columns' names
        record = {"point": p.index, "key": p.key}
        record |= {f"axis_{name}": i for name, i in p.axes.items()}
        record |= {f: (json.dumps(v) if isinstance(v, (list, dict)) else v) for f, v in p.overrides.items()}
        record |= {n: float(numbers.get(n, math.nan)) for n in NUMBERS}
        record |= {
            "feasible": bool(r.feasible),
            "fell": bool(r.fell),
            "first_failing_check": r.first_failing_check or "",
            "fall": r.fall or "",
            "wall_time_s": float(r.wall_time_s) if r.wall_time_s is not None else math.nan,
            "error": r.error or "",
        }
        records.append(record)
    return pd.DataFrame.from_records(records)


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None):
    """A distributed.Client on `scheduler` (an address), else on a LocalCluster of `workers`
    single-threaded processes (default: one per core), closed on exit."""
    from distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler) as client:
            yield client
        return
    n = workers or os.cpu_count() or 1
    with (
        LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0", env=SINGLE_THREAD_ENV
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def run_sweep(
    spec: SweepSpec,
    out,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    client=None,
    log=print,
) -> dict:
    """Run every unfinished point of `spec` on Dask and write the table and the maps into `out`.
    `client`: an existing distributed.Client; else one on `scheduler` (an address), else a
    LocalCluster of `workers` processes (default: one per core), one thread each. Returns
    {"table": DataFrame, "computed": n, "skipped": n, "failed": n, "figures": [...]}."""
    from tqdm import tqdm

    out = Path(out)
    pts = points(spec)  # validates every point before any work
    (out / "points").mkdir(parents=True, exist_ok=True)
    rows, todo = {}, []
    for p in pts:
        done = out / "points" / p.key / "row.json"
        if done.is_file():
            try:
                data = json.loads(done.read_text())
                data.pop("overrides", None)  # the point's own
                rows[p.key] = SweepRow.from_json(data)
                continue
            except (json.JSONDecodeError, UnicodeDecodeError, TypeError):
                pass  # a corrupt row is recomputed
        todo.append(p)
    skipped = len(pts) - len(todo)
    log(f"sweep {spec.path.name}: {len(pts)} points, {skipped} already done, {len(todo)} to compute")
    gait_bytes = spec.gait.read_bytes() if spec.gait else None
    if todo:
        stack = contextlib.ExitStack()  # the cluster this call starts, if it is given none
        if client is None:
            client = stack.enter_context(dask_client(scheduler, workers))
        try:
            from distributed import as_completed

            futures = {
                client.submit(
                    run_point,
                    p.config_yaml,
                    spec.stages,
                    spec.steps,
                    gait_bytes,
                    spec.robustness,
                    key=f"point-{p.key}",
                    pure=False,
                ): p
                for p in todo
            }
            bar = tqdm(total=len(todo), desc="points", unit="point", disable=not progress)
            for future in as_completed(futures):
                p = futures[future]
                try:
                    row, files = future.result()
                except Exception as e:  # the worker itself died
                    row, files = SweepRow(error=f"worker: {type(e).__name__}: {e}"), {}
                folder = out / "points" / p.key
                for name, data in files.items():
                    write_atomic(folder / name, data)
                write_atomic(folder / "config.yaml", p.config_yaml)
                # last: its presence marks the point done
                write_json(folder / "row.json", row.to_json() | {"overrides": p.overrides})
                rows[p.key] = row
                bar.update(1)
                if row.error:
                    bar.write(f"point {p.index} ({_label(p.overrides)}): {row.error}")
            bar.close()
        finally:
            stack.close()
    table = _table(spec, pts, rows)
    buf = io.BytesIO()
    table.to_parquet(buf, index=False)
    write_atomic(out / "sweep.parquet", buf.getvalue())
    write_atomic(out / "sweep.csv", table.to_csv(index=False))
    figures = sweep_figures(spec, table, out)
    failed = int((table["error"] != "").sum())
    log(
        f"computed {len(todo)}, skipped {skipped} (already done), failed {failed}; "
        f"table {out / 'sweep.parquet'} and sweep.csv, figures {', '.join(f.name for f in figures)}"
    )
    return {"table": table, "computed": len(todo), "skipped": skipped, "failed": failed, "figures": figures}
