"""``granflow schema``: the JSON Schema of run configs (for editors and docs)."""
from __future__ import annotations

import json

from granflow.config.schema import config_model


def add_parser(sub) -> None:
    p = sub.add_parser("schema", help="print the JSON Schema of configs")
    p.add_argument("-o", "--output", help="write to a file instead of stdout")
    p.set_defaults(func=main)


def main(args) -> int:
    text = json.dumps(config_model().model_json_schema(), indent=2)
    if args.output:
        with open(args.output, "w") as f:
            f.write(text + "\n")
    else:
        print(text)
    return 0
