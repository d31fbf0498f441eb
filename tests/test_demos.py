"""Every demo runs small; each declares 'run' or 'compare', and 'compare' ones match their goldens."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from glslkit.demos import DEMOS
from glslkit.testing import assert_image_close

GOLDEN = Path(__file__).resolve().parent / "golden"


@pytest.mark.parametrize("name", sorted(DEMOS))
def test_demo_runs_and_matches_its_golden(gpu, tmp_path, name):
    mod = DEMOS[name]
    assert getattr(mod, "CHECK", None) in ("run", "compare"), (
        f"demo {name} declares neither run nor compare"
    )
    written = mod.run(gpu, tmp_path, size=128)
    assert written
    for path in written:
        if path.suffix == ".mp4":
            assert path.stat().st_size > 1000
            continue
        img = np.asarray(Image.open(path).convert("RGB"))
        assert img.ndim == 3 and img.std() > 5, f"{path.name} looks blank"
        if mod.CHECK == "compare" and path.suffix == ".png":
            assert_image_close(
                img,
                GOLDEN / name / path.name,
                context=gpu,
                output_dir=tmp_path / "failures",
            )
