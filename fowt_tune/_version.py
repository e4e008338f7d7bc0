"""The package version (imports nothing: every layer may read it)."""

__version__ = "0.1.0"
