"""The example notebook runs (nbclient + ipykernel) and its cells show what they should:
pictures of a target, a texture and a capture, and the slider view."""

from __future__ import annotations

import base64
import io
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _pngs(cell) -> list[np.ndarray]:
    from PIL import Image

    return [np.asarray(Image.open(io.BytesIO(base64.b64decode(o["data"]["image/png"]))))
            for o in cell.get("outputs", []) if "image/png" in o.get("data", {})]  # fmt: skip


@pytest.mark.slow
def test_the_example_notebook_runs_and_shows_its_pictures(gpu):
    nbformat = pytest.importorskip("nbformat", reason="make test installs nbformat")
    nbclient = pytest.importorskip("nbclient", reason="make test installs nbclient")
    pytest.importorskip("ipykernel", reason="make test installs ipykernel")
    pytest.importorskip("ipywidgets", reason="make test installs ipywidgets")
    nb = nbformat.read(ROOT / "docs" / "notebook.ipynb", as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(ROOT / "docs")}})  # fmt: skip
    client.execute()  # a failed assert in a cell raises CellExecutionError here
    code = [c for c in nb.cells if c.cell_type == "code"]
    target, texture, capture = (_pngs(code[i]) for i in (1, 2, 3))
    assert target and target[0].shape[:2] == (160, 160) and target[0][..., :3].max() > 0
    ramp = texture[0][..., 0].astype(int)
    assert ramp.shape == (32, 64) and ramp[-1, 0] == 0 and ramp[0, -1] == 255  # 0..10 stretched
    assert capture and capture[0].max() > 0
    widget = code[4]["outputs"][0]["data"]
    assert "application/vnd.jupyter.widget-view+json" in widget
    assert "primitives" in code[5]["outputs"][0]["data"]["text/plain"]
