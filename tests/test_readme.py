"""The README's CLI table runs as written (outputs into a temporary folder; the two long ones
bounded: bench on a small board, watch for half a second)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from glslkit.cli import main

ROOT = Path(__file__).resolve().parents[1]
ROWS = re.findall(r"^\| `(\w+)` \| `(glslkit [^`]+)`", (ROOT / "README.md").read_text(), re.M)


def test_the_table_names_every_verb():
    from glslkit.cli import create_parser

    parser = create_parser()
    verbs = set(next(a for a in parser._actions if a.dest == "verb").choices)
    assert {v for v, _ in ROWS} == verbs


@pytest.mark.parametrize(("verb", "command"), ROWS, ids=[v for v, _ in ROWS])
def test_readme_command_runs(gpu, verb, command, tmp_path, monkeypatch):
    argv = shlex.split(command)[1:]
    assert argv[0] == verb
    argv = [str(ROOT / a) if a.startswith("examples/") else a for a in argv]
    if verb == "bench":
        argv[argv.index("--size") + 1] = "64"
        argv += ["--steps", "4"]
    if verb == "watch":
        argv[argv.index("--serve") + 1] = "0"
        argv += ["--duration", "0.5"]
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 0
