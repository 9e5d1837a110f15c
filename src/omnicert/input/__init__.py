"""The input: reading gains.yaml, validating it, building the Spec (docs/input.md)."""
