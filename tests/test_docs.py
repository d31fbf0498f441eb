"""The API reference builds with no warning (pdoc, warnings as errors), and every recipe in
docs/recipes.md runs as written."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RECIPES = re.findall(
    r"^## (.+?)\n.*?```python\n(.*?)```", (ROOT / "docs" / "recipes.md").read_text(), re.S | re.M
)


@pytest.mark.slow
def test_api_reference_builds_without_warnings(tmp_path):
    pytest.importorskip(
        "pdoc", reason="pdoc is not installed (pip install pdoc; make test installs it)"
    )
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "build_docs.py"), str(tmp_path)],
                       capture_output=True, text=True, timeout=300)  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    index = (tmp_path / "glslkit.html").read_text()
    import types

    import glslkit

    for name in glslkit.__all__:  # every public name has its entry (a module: its page)
        obj = getattr(glslkit, name)
        page = obj.__name__.rsplit(".", 1)[-1] if isinstance(obj, types.ModuleType) else name
        assert f'id="{name}"' in index or f"glslkit/{page}.html" in index, name
    for module in ("scene", "pipeline", "testing", "notebook", "gpu", "geometry", "images", "live"):
        assert (tmp_path / "glslkit" / f"{module}.html").exists(), module
    cli = (tmp_path / "cli.html").read_text()
    from glslkit.cli import VERBS, create_parser, verb_parser

    parser = create_parser()
    for verb in VERBS:  # every flag of every verb is on the CLI page
        assert f'id="{verb}"' in cli
        for action in verb_parser(parser, verb)._actions:
            for flag in action.option_strings:
                assert flag in cli, (verb, flag)
    recipes = (tmp_path / "glslkit" / "recipes.html").read_text()
    for title, _ in RECIPES:
        assert title.replace("'", "&#39;") in recipes, title


def test_recipes_are_there():
    assert len(RECIPES) >= 5


@pytest.mark.parametrize(("title", "code"), RECIPES, ids=[t for t, _ in RECIPES])
def test_recipe_runs(gpu, title, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if "def test_" in code:  # a shader test: run it with pytest, as its reader would
        (tmp_path / "test_recipe.py").write_text(code)
        r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_recipe.py"],
                           capture_output=True, text=True, timeout=300)  # fmt: skip
        assert r.returncode == 0, r.stdout[-3000:]
        assert "1 passed" in r.stdout
        return
    exec(compile(code, f"docs/recipes.md: {title}", "exec"), {"__name__": "__recipe__"})
