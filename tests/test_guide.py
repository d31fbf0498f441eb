"""Every example of the user guide (docs/guide/*.md) runs as written, so the guide cannot go
stale: each ```python block is executed, each `$ glslkit ...` line of a ```console block is
run through the CLI and must exit 0 (lines without `$ ` are shown output, not checked)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from glslkit.cli import main

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "guide"
EXAMPLES = ROOT / "examples"
PAGES = ("effects", "inputs", "targets", "blocks", "pipelines", "live", "debug", "batch", "testing")
FENCE = re.compile(r"^```(python|console)[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)
# `examples/...` as a whole argument or after NAME= (or a comma): the repository's folder
EXAMPLE_PATH = re.compile(r"(^|[=,])examples/")


def runnable_blocks(text: str) -> list[tuple[str, str]]:
    """(kind, code) of every ```python and ```console block of one page, in order; the code
    starts with as many blank lines as precede it on the page, so tracebacks name page lines."""
    return [(m.group(1), "\n" * text.count("\n", 0, m.start(2)) + m.group(2))
            for m in FENCE.finditer(text)]  # fmt: skip


def _collect() -> list:
    params = []
    for page in sorted(GUIDE.glob("*.md")):
        for n, (kind, code) in enumerate(runnable_blocks(page.read_text()), 1):
            params.append(pytest.param(page.name, kind, code, id=f"{page.stem}:{n}"))
    return params


def console_commands(code: str) -> list[list[str]]:
    """The argv (verb first) of every `$ glslkit ...` line, examples/ paths made absolute."""
    commands = []
    for line in code.splitlines():
        if not line.startswith("$ "):
            continue  # shown output
        words = shlex.split(line[2:])
        assert words[0] == "glslkit", f"a console line runs glslkit, not {words[0]!r}: {line}"
        commands.append([EXAMPLE_PATH.sub(rf"\g<1>{EXAMPLES.as_posix()}/", w) for w in words[1:]])
    return commands


def test_every_page_is_there_with_a_runnable_example():
    for name in PAGES:
        page = GUIDE / f"{name}.md"
        assert page.exists(), f"docs/guide/{name}.md is missing"
        blocks = runnable_blocks(page.read_text())
        assert blocks, f"docs/guide/{name}.md has no ```python or ```console block"
        for kind, code in blocks:
            if kind == "console":
                assert console_commands(code), f"{name}.md: a console block runs no command"
            else:  # an example checks what it shows
                assert re.search(r"^\s*assert\b", code, re.M), (
                    f"{name}.md: a python block has no assert"
                )


def test_console_paths_are_rewritten():
    argv = console_commands(
        "$ glslkit render examples/a.glsl --texture t=examples/b.png -o x.png\n"
    )
    assert argv == [["render", f"{EXAMPLES.as_posix()}/a.glsl", "--texture",
                     f"t={EXAMPLES.as_posix()}/b.png", "-o", "x.png"]]  # fmt: skip


@pytest.mark.parametrize(("page", "kind", "code"), _collect())
def test_guide_example_runs(gpu, page, kind, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if kind == "python":
        if (
            "glslkit.notebook" in code
        ):  # an extra (pip install 'glslkit[notebook]'; make test has it)
            pytest.importorskip("ipywidgets")
        exec(
            compile(code, f"docs/guide/{page}", "exec"),
            {"__name__": "__guide__", "EXAMPLES": EXAMPLES},
        )
        return
    for argv in console_commands(code):
        assert main(argv) == 0, f"docs/guide/{page}: glslkit {shlex.join(argv)} failed"
