"""The project's own suite runs on the glslkit pytest plugin (entry point `glslkit`)."""

from __future__ import annotations

import pytest


@pytest.fixture
def gpu(gl):
    """The plugin's `gl` context under the name the suite uses."""
    return gl
