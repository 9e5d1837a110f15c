"""``omnicert schema``: the JSON Schema of gains.yaml, of check's output or of input errors.

See docs/input.md and docs/verdicts.md#json.
"""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["run"]


def run(args: argparse.Namespace) -> int:
    """Print the JSON Schema ``args.which`` names; 0."""
    if args.which == "input":
        from omnicert.input.load import input_schema

        schema = input_schema()
    else:
        from omnicert.pipeline.schemas import error_schema, output_schema

        schema = output_schema() if args.which == "output" else error_schema()
    sys.stdout.write(json.dumps(schema, indent=2) + "\n")
    return 0
