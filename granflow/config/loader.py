"""Reading, overriding and validating run configs, with errors a person can act on.

Every error names the key path (``materials.ball.kn``), the offending value and what is
allowed. ``load_config`` is the one entry point used by the CLI and by tests.
"""
from __future__ import annotations

import copy
import os
import re
import typing
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import BaseModel, ValidationError

from granflow.config.checks import check_problems
from granflow.config.placement import placement_problems
from granflow.config.schema import (
    PARTICLE_SOURCES,
    config_model,
    did_you_mean,
    particle_source_problem,
)
from granflow.plugin_api.registry import Registry, get_registry


class ConfigError(ValueError):
    """An invalid config; ``problems`` holds one line per error."""

    def __init__(self, problems: list[str], source: str | None = "config"):
        self.problems = problems
        self.source = str(source) if source is not None else "config"
        source = self.source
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


def _mapping_without_duplicates(loader: _Loader, node: yaml.MappingNode, deep: bool = False):
    """A mapping, noting every key given twice in it (YAML itself keeps the last one silently,
    so a repeated ``kn:`` would quietly replace the first). Keys brought in by a merge
    (``<<: *anchor``) may be overridden; only keys written out twice count."""
    first: dict[Any, yaml.Mark] = {}
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=True)
        try:
            earlier = first.get(key)
        except TypeError:  # an unhashable key; the constructor below reports it
            continue
        mark = key_node.start_mark
        if earlier is not None:
            loader.__dict__.setdefault("duplicates", []).append(
                f"line {mark.line + 1}, column {mark.column + 1}: duplicate key {key!r} (first "
                f"given at line {earlier.line + 1}, column {earlier.column + 1}); a key may "
                "appear once in a mapping")
        else:
            first[key] = mark
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_Loader.construct_mapping = _mapping_without_duplicates  # type: ignore[method-assign]


def parse_yaml(text: str):
    """YAML text as Python data; ConfigError (with line numbers) for a key given twice in a
    mapping. yaml.YAMLError for text that is not YAML."""
    loader = _Loader(text)
    loader.duplicates = []
    try:
        data = loader.get_single_data()
    finally:
        loader.dispose()
    if loader.duplicates:
        raise ConfigError(loader.duplicates)
    return data


def read_yaml(path: str | Path, _seen: tuple[Path, ...] = ()) -> dict:
    """A config file as a mapping; ``extends: other.yaml`` (relative to this file) first reads
    that file and merges this one over it (mappings key by key, everything else replaced), so
    a variant lists only what it changes. The file paths it gives (``FILE_KEYS``) are taken
    from its own folder (``paths_from``)."""
    path = Path(path)
    if not path.exists():
        raise ConfigError([f"no such config file: {path}"], str(path))
    # named in the message itself: a caller may report the error under the top file's name
    name = f"{path} (extends: of {_seen[-1].name})" if _seen else str(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError([f"{name}: not UTF-8 text (byte {exc.start}: "
                           f"0x{exc.object[exc.start]:02x}); save it as UTF-8"],
                          str(path)) from None
    except OSError as exc:  # a directory, no permission
        raise ConfigError([f"{name}: cannot be read ({exc.strerror or exc})"],
                          str(path)) from None
    try:
        data = parse_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "unknown position"
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError([f"malformed YAML at {where}: {problem}"], str(path)) from None
    except ConfigError as exc:
        raise ConfigError(exc.problems, str(path)) from None
    if not isinstance(data, dict):
        raise ConfigError([f"the top level must be a mapping of keys, got {type(data).__name__}"],
                          str(path))
    base = data.pop("extends", None)
    paths_from(path.parent, data)
    if base is None:
        return data
    if not isinstance(base, str):
        raise ConfigError([f"extends: expected a file name, got {base!r}"], str(path))
    # read through the relative path (so that the paths it gives stay relative), compared
    # resolved (a cycle may go through other spellings of a file)
    base_path = Path(os.path.normpath(path.parent / base))
    if base_path.resolve() in _seen or base_path.resolve() == path.resolve():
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
        try:
            value = parse_yaml(text) if text.strip() else None
        except ConfigError as exc:
            raise ConfigError([f"--set {item}: {p}" for p in exc.problems]) from None
        except yaml.YAMLError as exc:
            problem = getattr(exc, "problem", None) or str(exc)
            raise ConfigError([f"--set {item}: the value is not valid YAML ({problem})"]) from None
        parts = key.strip().split(".")
        node: Any = data
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            where = ".".join(parts[: depth + 1])
            if isinstance(node, list):
                # digits only: int() would also take '-1' (Python's last item) and ' 1'
                idx = int(part) if re.fullmatch(r"[0-9]+", part) else -1
                if not 0 <= idx < len(node):
                    allowed = f"0..{len(node) - 1}" if node else "none: the list is empty"
                    raise ConfigError([f"--set {key}: '{where}' needs a list index "
                                       f"({allowed}; got '{part}')"])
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


_TYPE_TAGS = {"str", "float", "int", "bool", "none", "list", "dict", "tuple"}


def _is_union_tag(part: Any, node: Any) -> bool:
    """Whether an error location part names a union member (pydantic's ``float``,
    ``literal['auto']``, ``function-before[...]``, a ``kind`` value) rather than a key of the
    data."""
    if not isinstance(part, str):
        return False
    if isinstance(node, dict):
        if part in node:
            return False
        return node.get("kind") == part or "[" in part or part in _TYPE_TAGS
    return True  # a scalar or a list has no string keys


def _user_path(loc: tuple, data: Any) -> tuple:
    """Drop the union tags pydantic puts in error locations (damping.0.viscous.beta_n ->
    damping.0.beta_n, integration.dt.float -> integration.dt), so a path can be pasted into
    --set."""
    return _split_path(loc, data)[0]


def _split_path(loc: tuple, data: Any) -> tuple[tuple, tuple]:
    """An error location as (the path in the data, the union tags dropped from it)."""
    out = []
    tags = []
    node = data
    for part in loc:
        if _is_union_tag(part, node):
            tags.append(part)
            continue
        out.append(part)
        if isinstance(node, dict):
            node = node.get(part)
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
        else:
            node = None
    return tuple(out), tuple(tags)


def _other_branch_explains(e: dict, errors: list[dict], data: Any) -> bool:
    """Whether an error of one member of a union is noise beside another member's: a shape
    mismatch (``velocity: at most 2 items``) where another member matched the shape and found
    the problem inside (``velocity.1: got the boolean True``), or a missing tuple item (e.g.
    gravity.2 of the 3-component member of ``gravity: 2 or 3 components``) where another
    member reports a real problem beside it. Then only the real problem is worth a line."""
    path, tags = _split_path(tuple(e["loc"]), data)
    if not tags:
        return False
    missing_item = e["type"] == "missing" and path and isinstance(path[-1], int)
    for other in errors:
        opath, otags = _split_path(tuple(other["loc"]), data)
        if otags == tags or other["type"] == "missing":
            continue
        if len(opath) > len(path) and opath[:len(path)] == path:
            return True  # the other member matched the shape and found the real problem inside
        if missing_item and opath[:len(path) - 1] == path[:-1]:
            return True
    return False


# plugin sections of a config and the registry kind their ``kind`` tags name
_PLUGIN_SECTIONS = {"contact_model": "contact_model", "damping": "damping",
                    "wall_drivers": "wall_driver", "diagnostics": "diagnostic",
                    "contact": "submodel"}

_ALLOWED_BY_TYPE = {
    "finite_number": "allowed: finite numbers only (not .inf, -.inf or .nan; a number beyond "
                     "1.8e308 such as 1e999 reads as inf)",
    "bool_type": "allowed: true or false",
    "int_from_float": "allowed: a whole number",
}


def _unknown_kind(loc: tuple, tag: Any, registry: Registry) -> str | None:
    """The registry's explanation for an unknown ``kind`` in a plugin section, or None."""
    section = loc[0] if loc else None
    kind = _PLUGIN_SECTIONS.get(section)
    if kind is None:
        return None
    slot = loc[1] if kind == "submodel" and len(loc) > 1 and isinstance(loc[1], str) else None
    if kind == "submodel" and slot is None:
        return None
    return registry.unknown(kind, str(tag), slot=slot)


def format_errors(exc: ValidationError, model: type[BaseModel], data: dict,
                  registry: Registry | None = None) -> list[str]:
    """One line per problem: the key path (as for --set), what is wrong, the value given and
    what is allowed. Errors of the members of a union at the same path are joined ("...; or
    ...")."""
    registry = registry or get_registry()
    lines: list[str] = []
    by_path: dict[str, int] = {}  # union members' errors at one path share a line
    errors = exc.errors()
    for e in errors:
        if _other_branch_explains(e, errors, data):
            continue
        loc = _user_path(tuple(e["loc"]), data)
        path = ".".join(str(p) for p in loc) or "(top level)"
        msg = e["msg"]
        if e["type"] == "value_error" and "\n" in msg:
            # cross-reference problems are already formatted, one per line
            for line in msg.removeprefix("Value error, ").split("\n"):
                lines.append(line if not loc else f"{path}: {line}")
            continue
        if e["type"] == "extra_forbidden":
            allowed = _allowed_keys(model, tuple(e["loc"]), data)
            hint = (did_you_mean(loc[-1], allowed) + f"; allowed keys: {', '.join(allowed)}"
                    if allowed else "")
            lines.append(f"{path}: unknown key{hint}")
            continue
        if e["type"] == "union_tag_invalid":
            tag = (e.get("ctx") or {}).get("tag")
            text = _unknown_kind(loc, tag, registry)
            if text is None:  # a kind of the core schema (pack region, radius distribution)
                expected = str((e.get("ctx") or {}).get("expected_tags", ""))
                tags = [t.strip().strip("'") for t in expected.split(",") if t.strip()]
                text = (f"unknown kind {tag!r}{did_you_mean(tag, tags)}; allowed: "
                        f"{', '.join(tags)}")
            lines.append(f"{path}.kind: {text}")
            continue
        if msg.startswith("Value error, "):
            # our own validators' messages say what was given and what is allowed
            line = msg.removeprefix("Value error, ")
        else:
            got = "" if e["type"] == "missing" else f" (got {e.get('input')!r})"
            ctx = e.get("ctx") or {}
            allowed = ""
            if "expected" in ctx:
                allowed = f"; allowed: {ctx['expected']}"
            elif e["type"] in _ALLOWED_BY_TYPE:
                allowed = f"; {_ALLOWED_BY_TYPE[e['type']]}"
            line = f"{msg}{got}{allowed}"
        if path in by_path and loc:
            k = by_path[path]
            if line not in lines[k]:
                lines[k] += f"; or {line}"
            continue
        by_path[path] = len(lines)
        lines.append(f"{path}: {line}" if loc else line)
    return lines


def validate(raw: dict, source: str = "config", preset: bool = True):
    """Validate a raw mapping into a RunConfig, or raise ConfigError listing every problem.

    A 2D config that gives its law in the short form (``contact_model:`` + ``damping:``) is
    checked as written, then, with ``preset``, translated into sub-model slots
    (``granflow.config.presets``): the slot config is returned and keeps the written one
    (``cfg.as_written()``). The translation is exact or refused: a third-party whole law, an
    option the slots cannot reproduce, or a translation that is not a valid slot config raises
    ConfigError saying why and what to write instead (the slot engine is the only engine).
    ``preset=False`` returns the written form unchanged, for inspection: no engine runs it."""
    cfg = _validate(raw, source)
    if not preset or cfg.contact_model is None:
        return cfg
    from granflow.config.presets import NoSlotEquivalent, ThirdPartyWholeLaw, slots_from_whole_law

    try:
        translated = slots_from_whole_law(raw)
    except (ThirdPartyWholeLaw, NoSlotEquivalent, ValueError) as exc:  # no engine runs it
        raise ConfigError([str(exc)], source) from None
    try:
        # the cross-section checks (overlaps, placement, check expressions) were made on the
        # written form: the translation changes neither bodies nor walls nor checks
        slots = _validate(translated, source, cross_checks=False)
    except ConfigError as exc:
        raise ConfigError(["contact_model: its translation into sub-model slots is not a valid "
                           "config (write the law as `contact:` slots): " + problem
                           for problem in exc.problems], source) from None
    slots._written_as = cfg
    return slots


def _validate(raw: dict, source: str, cross_checks: bool = True):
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
    if not cross_checks:
        return cfg
    problems = (check_initial_overlaps(cfg) + placement_problems(cfg)
                + check_problems(cfg, get_registry()))
    if problems:
        raise ConfigError(problems, source)
    return cfg


def load_config(path: str | Path, overrides: list[str] | None = None):
    """Read a YAML config, apply ``--set`` overrides and validate it."""
    try:
        raw = apply_overrides(read_yaml(path), overrides or [])
    except ConfigError as exc:
        raise ConfigError(exc.problems, str(path)) from None
    return validate(raw, str(path))


# The keys of a config that name files. The one rule (docs/getting-started.md#paths-in-a-config):
# a relative path written in a config file is taken from the folder of that file (as
# ``extends:`` is), whichever file extends it and wherever granflow is run from; a path given
# on the command line (-o, --set) or in a mapping passed from Python is taken from the current
# folder, as any command-line path.
FILE_KEYS = ("output.path", "start_from.checkpoint", "walls.*.mesh.file")


def paths_from(folder: Path, raw) -> None:
    """Make the relative paths at ``FILE_KEYS`` in one file's mapping relative to ``folder``
    (the file's folder; the result stays relative when the folder is)."""
    if not isinstance(raw, dict):
        return

    def fix(node: dict, key: str) -> None:
        value = node.get(key)
        if isinstance(value, str) and value and not Path(value).is_absolute():
            node[key] = os.path.normpath(os.path.join(folder, value))

    for section, key in (("output", "path"), ("start_from", "checkpoint")):
        if isinstance(raw.get(section), dict):
            fix(raw[section], key)
    walls = raw.get("walls")
    for w in walls if isinstance(walls, list) else ():
        mesh = w.get("mesh") if isinstance(w, dict) else None
        if isinstance(mesh, dict):
            fix(mesh, "file")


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
