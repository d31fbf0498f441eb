"""The README's CLI table runs as written (outputs into a temporary folder; the two long ones
bounded: bench on a small board, watch for half a second)."""

from __future__ import annotations

import re
import shlex
import shutil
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


def _bounded(verb: str, argv: list[str]) -> list[str]:
    """A command as written, on the repository's examples, with the two long ones bounded."""
    if "--spirv" in argv and shutil.which("glslangValidator") is None:
        pytest.skip("glslangValidator is not installed (apt-get install glslang-tools; "
                    "make test installs it as root)")  # fmt: skip
    argv = [str(ROOT / a) if a.startswith("examples/") else a for a in argv]
    if verb == "bench":
        argv[argv.index("--size") + 1] = "64"
        argv += ["--steps", "4"]
    if verb == "watch":
        argv[argv.index("--serve") + 1] = "0"
        argv += ["--duration", "0.5"]
    return argv


@pytest.mark.parametrize(("verb", "command"), ROWS, ids=[v for v, _ in ROWS])
def test_readme_command_runs(gpu, verb, command, tmp_path, monkeypatch):
    argv = shlex.split(command)[1:]
    assert argv[0] == verb
    monkeypatch.chdir(tmp_path)
    assert main(_bounded(verb, argv)) == 0


def _examples() -> list[tuple[str, str]]:
    from glslkit.cli import VERBS, _verbs

    return [(v, m.EXAMPLE) for v, m in _verbs().items() if v in VERBS]


@pytest.mark.parametrize(("verb", "command"), _examples(), ids=[v for v, _ in _examples()])
def test_each_verbs_help_example_runs(gpu, verb, command, tmp_path, monkeypatch):
    """The example `glslkit VERB --help` shows (and `glslkit --help` lists) runs as written."""
    argv = shlex.split(command)[1:]
    assert argv[0] == verb
    monkeypatch.chdir(tmp_path)
    assert main(_bounded(verb, argv)) == 0


def test_the_readme_debug_output_is_what_debug_prints(gpu, capsys, monkeypatch):
    """The figures in the README's debug block are the ones the command prints now."""
    text = (ROOT / "README.md").read_text()
    block = re.search(r"```\n\$ (glslkit debug [^\n]+)\n(.*?)```", text, re.S)
    assert block is not None
    monkeypatch.chdir(ROOT)
    assert main(shlex.split(block.group(1))[1:]) == 0
    printed = capsys.readouterr().out.splitlines()
    if not gpu.caps.is_software:  # GL leaves vertex (post-transform cache) and fragment (helper
        # invocations, early depth) counts to the driver; the README shows llvmpipe's
        printed = [_driver_free(line) for line in printed]
    for line in block.group(2).splitlines():
        if line.strip() and line.strip() != "...":
            want = line if gpu.caps.is_software else _driver_free(line)
            assert want in printed, f"README shows {line!r}; debug prints:\n" + "\n".join(printed)


def _driver_free(line: str) -> str:
    """An invocations line without the two counts GL lets each driver choose."""
    return re.sub(r"(vertex|fragment) shader [\d,]+(, )?", "", line).rstrip(", ")
