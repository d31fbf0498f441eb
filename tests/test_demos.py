"""Every demo runs, small."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from glslkit.demos import DEMOS


@pytest.mark.parametrize("name", sorted(DEMOS))
def test_demo_runs(gpu, tmp_path, name):
    mod = DEMOS[name]
    assert mod.CHECK in ("run", "compare")
    written = mod.run(gpu, tmp_path, size=128)
    assert written
    for path in written:
        img = np.asarray(Image.open(path))
        assert img.ndim == 3 and img[..., :3].std() > 5, f"{path.name} looks blank"
