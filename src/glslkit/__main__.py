"""`python -m glslkit`: the same as the `glslkit` command."""

import sys

from .cli import console

sys.exit(console())
