"""Reading, overriding and validating run configs, with errors a person can act on.

Every error names the key path (``materials.ball.kn``), the offending value and what is
allowed. ``load_config`` is the one entry point used by the CLI and by tests.
"""
from __future__ import annotations

import copy
import re
import typing
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import BaseModel, ValidationError

from granflow.config.schema import PARTICLE_SOURCES, config_model, particle_source_problem


class ConfigError(ValueError):
    """An invalid config; ``problems`` holds one line per error."""

    def __init__(self, problems: list[str], source: str = "config"):
        self.problems = problems
        super().__init__(f"{source}: {len(problems)} problem(s)\n  " + "\n  ".join(problems))


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, with YAML 1.2 floats: ``1e8`` and ``1.0e8`` are numbers
    (YAML 1.1 would read them as strings)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)
                |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def parse_yaml(text: str):
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass


def read_yaml(path: str | Path, _seen: tuple[Path, ...] = ()) -> dict:
    """A config file as a mapping; ``extends: other.yaml`` (relative to this file) first reads
    that file and merges this one over it (mappings key by key, everything else replaced), so
    a variant lists only what it changes."""
    path = Path(path)
    if not path.exists():
        raise ConfigError([f"no such config file: {path}"], str(path))
    text = path.read_text()
    try:
        data = parse_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "unknown position"
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError([f"malformed YAML at {where}: {problem}"], str(path)) from None
    if not isinstance(data, dict):
        raise ConfigError([f"the top level must be a mapping of keys, got {type(data).__name__}"],
                          str(path))
    base = data.pop("extends", None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise ConfigError([f"extends: expected a file name, got {base!r}"], str(path))
    base_path = (path.parent / base).resolve()
    if base_path in _seen or base_path == path.resolve():
        raise ConfigError([f"extends: '{base}' extends itself (through "
                           f"{' -> '.join(p.name for p in _seen)})"], str(path))
    return merge(read_yaml(base_path, (*_seen, path.resolve())), data)


def merge(base: dict, over: dict) -> dict:
    """``over`` merged onto ``base``: mappings recursively, other values replaced."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def apply_overrides(raw: dict, overrides: list[str]) -> dict:
    """Apply ``dotted.key=value`` overrides (value parsed as YAML; list items by index)."""
    data = copy.deepcopy(raw)
    for item in overrides:
        if "=" not in item:
            raise ConfigError([f"--set '{item}': expected dotted.key=value"])
        key, _, text = item.partition("=")
        value = parse_yaml(text) if text.strip() else None
        parts = key.strip().split(".")
        node: Any = data
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            where = ".".join(parts[: depth + 1])
            if isinstance(node, list):
                try:
                    idx = int(part)
                    node[idx]  # noqa: B018 - index check
                except (ValueError, IndexError):
                    raise ConfigError([f"--set {key}: '{where}' needs a list index "
                                       f"0..{len(node) - 1}"]) from None
                if last:
                    node[idx] = value
                else:
                    node = node[idx]
            elif isinstance(node, dict):
                if last:
                    node[part] = value
                else:
                    node = node.setdefault(part, {})
            else:
                raise ConfigError([f"--set {key}: '{'.'.join(parts[:depth])}' is a value, "
                                   "not a section"])
    return data


def _allowed_keys(model: type[BaseModel], loc: tuple, data: Any) -> list[str] | None:
    """Walk the model along an error location; the field names allowed at its end."""
    cur: Any = model
    node = data
    for part in loc[:-1]:
        origin = typing.get_origin(cur)
        if isinstance(cur, type) and issubclass(cur, BaseModel):
            f = cur.model_fields.get(part) if isinstance(part, str) else None
            if f is None:
                return None
            cur = f.annotation
            node = node.get(part) if isinstance(node, dict) else None
            continue
        if origin is typing.Annotated:
            cur = typing.get_args(cur)[0]
            origin = typing.get_origin(cur)
        args = typing.get_args(cur)
        if origin in (list, tuple) and isinstance(part, int):
            cur = args[0]
            node = node[part] if isinstance(node, list) and part < len(node) else None
        elif origin is dict:
            cur = args[1]
            node = node.get(part) if isinstance(node, dict) else None
        elif origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
            members = [a for a in args if isinstance(a, type) and issubclass(a, BaseModel)]
            match = [m for m in members if m.model_fields.get("kind") is not None
                     and m.model_fields["kind"].default == part]
            if match:
                cur = match[0]
            elif len(members) == 1:
                cur = members[0]
                return _allowed_keys(cur, (part, *loc[loc.index(part) + 1:]), node)
            else:
                return None
        else:
            return None
    # unwrap containers at the end
    while True:
        origin = typing.get_origin(cur)
        if origin is typing.Annotated:
            cur = typing.get_args(cur)[0]
        elif origin in (typing.Union,) and len(typing.get_args(cur)) > 0:
            kinds = [a for a in typing.get_args(cur) if isinstance(a, type)
                     and issubclass(a, BaseModel)]
            if len(kinds) == 1:
                cur = kinds[0]
            else:
                return None
        else:
            break
    if isinstance(cur, type) and issubclass(cur, BaseModel):
        return list(cur.model_fields)
    return None


def _user_path(loc: tuple, data: Any) -> tuple:
    """Drop the union tags pydantic puts in error locations (damping.0.viscous.beta_n ->
    damping.0.beta_n), so a path can be pasted into --set."""
    out = []
    node = data
    for part in loc:
        if isinstance(node, dict) and isinstance(part, str) and part not in node \
                and node.get("kind") == part:
            continue
        out.append(part)
        if isinstance(node, dict):
            node = node.get(part)
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
        else:
            node = None
    return tuple(out)


def format_errors(exc: ValidationError, model: type[BaseModel], data: dict) -> list[str]:
    lines = []
    for e in exc.errors():
        loc = _user_path(tuple(e["loc"]), data)
        path = ".".join(str(p) for p in loc) or "(top level)"
        msg = e["msg"]
        if e["type"] == "value_error" and "\n" in msg or msg.startswith("Value error, "):
            # cross-reference problems are already formatted, one per line
            for line in msg.removeprefix("Value error, ").split("\n"):
                lines.append(line if not loc else f"{path}: {line}")
            continue
        if e["type"] == "extra_forbidden":
            allowed = _allowed_keys(model, tuple(e["loc"]), data)
            hint = f"; allowed keys: {', '.join(allowed)}" if allowed else ""
            lines.append(f"{path}: unknown key{hint}")
            continue
        got = "" if e["type"] == "missing" else f" (got {e.get('input')!r})"
        ctx = e.get("ctx") or {}
        allowed = ""
        if "expected" in ctx:
            allowed = f"; allowed: {ctx['expected']}"
        lines.append(f"{path}: {msg}{got}{allowed}")
    return lines


def validate(raw: dict, source: str = "config"):
    """Validate a raw mapping into a RunConfig, or raise ConfigError listing every problem."""
    model = config_model()
    try:
        cfg = model.model_validate(raw)
    except ValidationError as exc:
        problems = format_errors(exc, model, raw)
        # the cross-section checks only run on valid sections; the particle source can be
        # checked on the raw mapping already, so it is reported with the other errors
        missing = particle_source_problem([k for k in PARTICLE_SOURCES if raw.get(k)])
        if missing and missing not in problems:
            problems.append(missing)
        raise ConfigError(problems, source) from None
    problems = check_initial_overlaps(cfg)
    if problems:
        raise ConfigError(problems, source)
    return cfg


def load_config(path: str | Path, overrides: list[str] | None = None):
    """Read a YAML config, apply ``--set`` overrides and validate it."""
    try:
        raw = apply_overrides(read_yaml(path), overrides or [])
    except ConfigError as exc:
        raise ConfigError(exc.problems, str(path)) from None
    _mesh_files_from(Path(path).parent, raw)
    return validate(raw, str(path))


def _mesh_files_from(folder: Path, raw) -> None:
    """Relative ``walls.*.mesh.file`` paths are taken from the config file's folder."""
    walls = raw.get("walls") if isinstance(raw, dict) else None
    for w in walls if isinstance(walls, list) else ():
        mesh = w.get("mesh") if isinstance(w, dict) else None
        if isinstance(mesh, dict) and isinstance(mesh.get("file"), str):
            if not Path(mesh["file"]).is_absolute():
                mesh["file"] = str(folder / mesh["file"])


def check_initial_overlaps(cfg) -> list[str]:
    """Particles overlapping each other by more than the smaller radius are an error (2D: in
    the x-y plane; 3D: in space)."""
    if len(cfg.particles) < 2:
        return []
    dim = getattr(cfg, "dimension", 2)
    pos = np.array([(p.x, p.y, p.z)[:dim] for p in cfg.particles])
    r = np.array([p.radius for p in cfg.particles])
    cell = 2.0 * r.max()
    keys: dict[tuple, list[int]] = {}
    cells = np.floor(pos / cell).astype(np.int64)
    for i in range(len(r)):
        keys.setdefault(tuple(cells[i]), []).append(i)
    offsets = np.array(np.meshgrid(*[(-1, 0, 1)] * dim)).reshape(dim, -1).T
    out = []
    for key, members in keys.items():
        cand = [j for off in offsets for j in keys.get(tuple(np.add(key, off)), ())]
        cand = np.array(cand)
        for i in members:
            js = cand[cand > i]
            if js.size == 0:
                continue
            d = np.linalg.norm(pos[js] - pos[i], axis=1)
            overlap = r[i] + r[js] - d
            bad = overlap > np.minimum(r[i], r[js])
            for j, ov in zip(js[bad], overlap[bad], strict=True):
                out.append(f"particles.{i} and particles.{j}: initial overlap {ov:.4g} m exceeds "
                           "the smaller radius (allowed: overlap < radius)")
                if len(out) >= 20:
                    return out + ["... (further overlaps not listed)"]
    return out


def dump_yaml(cfg) -> str:
    """The resolved config as YAML text (written into every output file)."""
    return yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False)
