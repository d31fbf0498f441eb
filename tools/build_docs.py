"""Build the API reference with pdoc: `make docs` (or python tools/build_docs.py OUT_DIR).

glslkit imports some names lazily (a CLI verb loads only what it uses); pdoc reads a module's
namespace, so they are resolved first. Any warning pdoc gives is an error here: a docstring
reference that does not resolve, a name in __all__ that cannot be imported.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path


def build(out: Path) -> list[Path]:
    warnings.simplefilter("error")
    import pdoc

    import glslkit
    import glslkit.geometry as geometry
    import glslkit.gpu as gpu
    import glslkit.scene as scene

    for module in (glslkit, gpu, geometry, scene):  # lazy names into the namespace pdoc reads
        for name in getattr(module, "__all__", ()):
            if name not in vars(module):
                setattr(module, name, getattr(module, name))
    # the library and its submodules; the CLI, demos and benchmarks are programs, not API
    # (pdoc walks only the submodules glslkit.__all__ names; the rest are listed)
    modules = ["glslkit", "glslkit.recipes", "glslkit.geometry", "glslkit.gpu", "glslkit.live",
               "glslkit.errors", "glslkit.images", "!glslkit.cli", "!glslkit.demos",
               "!glslkit.benchmarks"]  # fmt: skip
    pdoc.render.configure(docformat="markdown", footer_text="glslkit API reference",
                          search=True, show_source=True)  # fmt: skip
    pdoc.pdoc(*modules, output_directory=out)
    return sorted(out.rglob("*.html"))


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "build/docs")
    pages = build(out)
    print(f"wrote {len(pages)} pages to {out}/ (open {out}/glslkit.html)")
