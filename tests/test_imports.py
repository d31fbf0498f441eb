"""The layers of DESIGN.md hold: no import runs back up them, nothing outside cli/ imports cli/,
and the only circle left is gpu/'s factories (Context makes what imports Context)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

TOOL = Path(__file__).resolve().parents[1] / "tools" / "import_graph.py"


def _tool():
    spec = importlib.util.spec_from_file_location("import_graph", TOOL)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_import_graph_follows_the_layers():
    circles, upward, into_cli = _tool().report()
    assert upward == []
    assert into_cli == []
    assert all(all(m.startswith("glslkit.gpu.") for m in c) for c in circles), circles
    assert len(circles) <= 1
