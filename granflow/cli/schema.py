"""``granflow schema``: the JSON Schema of config files, for editors and validators.

The schema accepts ``extends:`` variants and fragments (``granflow.config.json_schema``);
``--model`` prints the pydantic model's own schema of a complete, merged config instead.
"""
from __future__ import annotations

import json

from granflow.cli import verbosity
from granflow.config.json_schema import editor_schema, material_keys
from granflow.config.schema import config_model
from granflow.plugin_api.registry import get_registry


def add_parser(sub) -> None:
    p = sub.add_parser("schema", help="print the JSON Schema of configs")
    p.add_argument("-o", "--output", help="write to a file instead of stdout")
    p.add_argument("--model", action="store_true", help="the schema of a complete config "
                   "after 'extends' is resolved (the pydantic model's), not the editor schema")
    p.set_defaults(func=main)


def main(args) -> int:
    schema = config_model().model_json_schema()
    text = json.dumps(schema if args.model else editor_schema(schema, material_keys(get_registry())),
                      indent=2)
    if args.output:
        with open(args.output, "w") as f:
            f.write(text + "\n")
    else:
        print(text, file=verbosity.data_out())  # the product: kept with -q
    return 0
