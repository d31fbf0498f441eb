"""The project's own suite runs on the glslkit pytest plugin (entry point `glslkit`)."""

from __future__ import annotations

import signal

import pytest

# The Ctrl-C tests send SIGINT to the processes they start. A suite started as a background job
# of a shell without job control (`(make test &)`) inherits SIGINT ignored, as POSIX says, and
# so would those processes: they would never see the Ctrl-C the tests send
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def gpu(gl):
    """The plugin's `gl` context under the name the suite uses."""
    return gl
