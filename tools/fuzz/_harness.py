"""Run a one-input function under atheris (coverage-guided), e.g.
`python tools/fuzz/fuzz_glsl.py -max_total_time=300`; `make fuzz` runs each for a while."""

from __future__ import annotations

import sys
from collections.abc import Callable


def run(one_input: Callable[[bytes], None]) -> None:
    import atheris

    atheris.instrument_all()
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()
