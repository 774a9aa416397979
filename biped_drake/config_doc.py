"""docs/config.md, made from config.py: every field with its default and the unit and source its
comment gives. `python -m biped_drake.config_doc > docs/config.md`; a test keeps the two equal."""

from __future__ import annotations

import ast
import dataclasses as dc
import io
import tokenize
import typing
from pathlib import Path

from biped_drake import config as config_module

SOURCE = Path(config_module.__file__)
INLINE_TYPES = ("JointValues",)  # one row, the six joints' values together


def _comments() -> dict[int, str]:
    out = {}
    for tok in tokenize.generate_tokens(io.StringIO(SOURCE.read_text()).readline):
        if tok.type == tokenize.COMMENT:
            out[tok.start[0]] = tok.string.lstrip("#").strip()
    return out


def _field_comments() -> dict[tuple[str, str], str]:
    """(class name, field name) -> the comment on the field's lines."""
    comments = _comments()
    out = {}
    for node in ast.parse(SOURCE.read_text()).body:
        if isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    lines = range(item.lineno, item.end_lineno + 1)
                    out[(node.name, item.target.id)] = next((comments[n] for n in lines if n in comments), "")
    return out


def _value(v) -> str:
    if dc.is_dataclass(v):
        return ", ".join(f"{f.name} {_value(getattr(v, f.name))}" for f in dc.fields(v))
    if isinstance(v, float):
        return f"{v:g}"
    if v == "":
        return '""'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_value(x)}" for k, x in v.items()) + "}" if v else "{}"
    return str(v)


def _rows(obj, prefix: str, notes) -> list[str]:
    rows = []
    hints = typing.get_type_hints(type(obj))
    for f in dc.fields(obj):
        value = getattr(obj, f.name)
        name = f"{prefix}{f.name}"
        comment = notes.get((type(obj).__name__, f.name), "")
        if dc.is_dataclass(value) and getattr(hints[f.name], "__name__", "") not in INLINE_TYPES:
            if comment:
                rows.append(f"| `{name}` | | {comment.replace('|', '/')} |")
            rows += _rows(value, f"{name}.", notes)
        else:
            rows.append(f"| `{name}` | `{_value(value)}` | {comment.replace('|', '/')} |")
    return rows


def config_markdown() -> str:
    """The whole of docs/config.md."""
    notes = _field_comments()
    default = config_module.BipedConfig()
    out = [
        "# The config",
        "",
        "Every field of `biped_drake/config.py`, with its default (the code's, which `configs/paper.yaml`",
        "restates) and the unit and source its comment gives: a table, section or equation of the paper",
        '(`docs/paper.md`), or "assumption"; the reasons are in `docs/config_notes.md`, by field. A config',
        "is YAML; `base: FILE` takes another config's fields and overrides a few (`configs/readings/`).",
        "`load_config` refuses an unknown field, a wrong type or an out-of-range value, and names the",
        "field. Made by `python -m biped_drake.config_doc`; a test checks it against `config.py`.",
        "",
    ]
    for f in dc.fields(default):
        section = getattr(default, f.name)
        doc = (type(section).__doc__ or "").strip().splitlines()[0]
        out += [f"## `{f.name}`", "", doc, "", "| field | default | unit, source |", "|---|---|---|"]
        out += _rows(section, f"{f.name}.", notes)
        out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    print(config_markdown(), end="")
