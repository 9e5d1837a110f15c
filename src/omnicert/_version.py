"""The version of omnicert and of its JSON output contract (a leaf: it imports nothing)."""

__all__ = ["SCHEMA_VERSION", "__version__"]

__version__ = "0.1.0"
#: Version of the JSON output contract (docs/verdicts.md#json).
SCHEMA_VERSION = 2
