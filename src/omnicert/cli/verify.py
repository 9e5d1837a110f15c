"""``omnicert verify``: re-prove a certificate file, VALID or INVALID (docs/verdicts.md#verify)."""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["run"]


def run(args: argparse.Namespace) -> int:
    """Verify ``args.certificate``; 0 when valid, 1 when not."""
    from omnicert.certificate import read_certificate, verify_document
    from omnicert.input.load import load_spec, spec_from_document

    document = read_certificate(args.certificate)
    spec = load_spec(args.spec) if args.spec else None
    result = verify_document(
        document,
        lambda doc: spec_from_document(doc, file="<certificate spec>"),
        spec,
        file=args.certificate,
    )
    if args.format == "json":
        out = {
            "valid": result.valid,
            "reason": result.reason,
            "checks": list(result.checks),
            "covered": [c.to_dict() for c in result.covered],
        }
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
    else:
        for c in result.checks:
            sys.stdout.write(f"ok: {c}\n")
        for cov in result.covered:
            sys.stdout.write(f"covered: {cov.kind.value}: {cov.text} ({cov.proof}, {cov.method})\n")
        if result.valid:
            sys.stdout.write(f"VALID: {args.certificate}\n")
        else:
            sys.stdout.write(f"INVALID: {result.reason}\n")
    return 0 if result.valid else 1
