"""Warm starts: a step's parameters and durations read from a Gait or a warm-start YAML, and
written as one."""

from __future__ import annotations

WARM_START_SCHEMA = "biped_drake.warm_start/1"


def load_warm_start(path):
    """A Gait (.npz) with stored parameters, or a warm-start YAML; dict(parameters, durations_s)."""
    from pathlib import Path

    import yaml

    from biped_drake.gait import Gait, GaitFileError

    path = Path(path)
    if path.suffix in (".yaml", ".yml"):
        if not path.is_file():
            raise GaitFileError(f"{path}: warm-start file not found")
        try:
            doc = yaml.safe_load(path.read_text())
        except yaml.YAMLError as e:
            raise GaitFileError(f"{path}: not YAML ({e})") from None
        if isinstance(doc, dict) and doc.get("schema") == WARM_START_SCHEMA:
            return {"parameters": doc["parameters"], "durations_s": doc["durations_s"]}
        path = path.with_suffix(".npz")
    gait = Gait.load(path)
    if "parameters" not in gait.info:
        raise GaitFileError(f"{path}: this gait stores no optimizer parameters to start from")
    return {"parameters": gait.info["parameters"], "durations_s": gait.info["durations_s"]}


def save_warm_start(gait, path, *, config_path: str, note: str):
    """Write a Gait's optimizer parameters and durations as a warm-start YAML (atomic)."""
    import yaml

    from biped_drake.io import write_atomic

    info = gait.info
    doc = {
        "schema": WARM_START_SCHEMA,
        "note": note,
        "config": config_path,
        "spring_mode": info["spring_mode"],
        "free_rest_angles": info["free_rest_angles"],
        "J": float(info["J"]),
        "durations_s": [float(d) for d in info["durations_s"]],
        "parameters": [round(float(v), 12) for v in info["parameters"]],
    }
    return write_atomic(path, yaml.safe_dump(doc, sort_keys=False, width=100))
