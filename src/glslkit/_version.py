"""The one version number: the package metadata (pyproject's dynamic version) and --version."""

__version__ = "0.3.0"
