"""The JSON Schema of config files for editors and validators (``granflow schema``).

The pydantic model (``granflow.config.schema.config_model``) describes a *complete* config,
after ``extends:`` has been resolved. A file that says ``extends: base.yaml`` holds only what it
changes (``granflow.config.loader.read_yaml`` merges mappings key by key and replaces
everything else), and a fragment such as ``configs/hopper/_base.yaml`` holds only the shared
part. So the editor schema differs from the model's schema in three ways:

* the top level requires no section (which sections a run needs is checked on the merged
  config by ``granflow validate``), and accepts ``extends`` (a file name) besides the model's
  keys;
* a file with ``extends`` is checked as a *variant*: every mapping it gives may be partial (its
  keys are merged onto the base's), down to any depth, while each list it gives replaces the
  base's list and so is checked as complete; unions become ``anyOf`` (partial members can
  overlap);
* ``$schema`` (draft 2020-12) and ``$id`` say what the document is;
* ``materials`` take ``density``, ``friction`` and the per-material keys of the installed
  contact models and sub-models (:func:`material_keys`) and nothing else, so an editor flags a
  misspelt key; whether a key suits the chosen law is checked by ``granflow validate``.

Wrong keys (``additionalProperties: false``), wrong types and out-of-range values fail in
both cases. See docs/getting-started.md for the editor setup.
"""
from __future__ import annotations

import copy
import json

DRAFT = "https://json-schema.org/draft/2020-12/schema"
SCHEMA_ID = "urn:granflow:config-schema"
VARIANT = "Variant"  # suffix of the $defs entries of partial (variant) models

EXTENDS = {"type": "string", "title": "Extends",
           "description": "config file (relative to this one) that this file is merged onto: "
                          "its mappings key by key, everything else replaced"}


def material_keys(registry) -> dict[str, dict]:
    """Every per-material key of the installed contact models and sub-models (``registry``:
    ``granflow.plugin_api.registry.Registry``), each with its JSON Schema (one model's, or
    ``anyOf`` where models bound it differently) and the models that take it."""
    found: dict[str, list[tuple[str, dict]]] = {}
    for kind in ("contact_model", "submodel"):
        for name, cls in sorted(registry.plugins.get(kind, {}).items()):
            params = getattr(cls, "MaterialParams", None)
            if params is None:
                continue
            props = params.model_json_schema().get("properties", {})
            for key, schema in props.items():
                plain = {k: v for k, v in schema.items() if k not in ("title", "description")}
                found.setdefault(key, []).append((f"{kind} {name}", plain))
    out = {}
    for key, uses in found.items():
        kinds = [json.loads(k) for k in dict.fromkeys(json.dumps(s, sort_keys=True)
                                                       for _, s in uses)]
        if any("$ref" in json.dumps(k) for k in kinds):
            schema = {}  # a nested model of a plugin's: left to granflow validate
        else:
            schema = kinds[0] if len(kinds) == 1 else {"anyOf": kinds}
        schema["description"] = "per-material key of " + ", ".join(u for u, _ in uses)
        out[key] = schema
    return out


def editor_schema(model_schema: dict, materials: dict[str, dict] | None = None) -> dict:
    """The editor schema for ``model_schema`` (``RunConfig.model_json_schema()``); with
    ``materials`` (:func:`material_keys`), a material takes only those keys besides its
    own."""
    full = copy.deepcopy(model_schema)
    defs = full.pop("$defs", {})
    if materials is not None and "Material" in defs:
        mat = defs["Material"]
        mat["properties"] = {**materials, **mat.get("properties", {})}
        mat["additionalProperties"] = False
    # top level: no required sections, 'extends' allowed
    complete = {k: v for k, v in full.items() if k != "required"}
    variant_defs: dict[str, dict] = {}
    pending = []

    def partial(node):
        if isinstance(node, list):
            return [partial(n) for n in node]
        if not isinstance(node, dict):
            return node
        out = {}
        for key, value in node.items():
            if key == "$ref" and value.startswith("#/$defs/"):
                name = value.rsplit("/", 1)[1]
                if name not in variant_defs:
                    variant_defs[name] = {}  # placeholder: filled below (refs may recurse)
                    pending.append(name)
                out[key] = f"#/$defs/{name}{VARIANT}"
            elif key in ("required", "discriminator"):
                continue
            elif key == "properties":
                out[key] = {p: partial(s) for p, s in value.items()}
            elif key in ("additionalProperties", "anyOf", "allOf"):
                out[key] = partial(value)
            elif key == "oneOf":
                out["anyOf"] = partial(value)
            else:  # items / prefixItems (a list is replaced whole), keywords, annotations
                out[key] = copy.deepcopy(value)
        return out

    root_variant = partial(complete)
    while pending:
        name = pending.pop()
        variant_defs[name] = partial(defs[name])
    all_defs = dict(defs)
    all_defs.update({f"{name}{VARIANT}": s for name, s in variant_defs.items()})
    complete_name = full.get("title", "RunConfig")
    all_defs[complete_name] = complete
    root_variant["properties"] = {"extends": EXTENDS, **root_variant.get("properties", {})}
    description = (full.get("description") or "").strip() + (
        "\n\nA file with `extends: other.yaml` may give any mapping in part (it is merged "
        "onto the other file); without `extends` the file is checked as a complete config, "
        "except that no top-level section is required here.")
    root_variant.pop("title", None)
    root_variant.pop("description", None)
    return {
        "$schema": DRAFT,
        "$id": SCHEMA_ID,
        "title": complete_name,
        "description": description,
        **root_variant,
        "if": {"required": ["extends"]},
        "else": {"$ref": f"#/$defs/{complete_name}"},
        "$defs": all_defs,
    }
