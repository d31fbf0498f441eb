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
    # (glslkit.__all__ names every public submodule: pdoc walks them from there)
    modules = ["glslkit", "!glslkit.cli", "!glslkit.demos", "!glslkit.benchmarks"]
    pdoc.render.configure(docformat="markdown", footer_text="glslkit API reference",
                          search=True, show_source=True)  # fmt: skip
    pdoc.pdoc(*modules, output_directory=out)
    (out / "cli.html").write_text(cli_reference())
    return sorted(out.rglob("*.html"))


def cli_reference() -> str:
    """Every verb's usage and flags, as `glslkit VERB --help` prints them: one HTML page made
    from the parsers themselves, so it cannot drift from the tool."""
    import html

    from glslkit.cli import VERBS, create_parser, verb_parser

    parser = create_parser()
    parts = [f"<h1>glslkit command line</h1><pre>{html.escape(parser.format_help())}</pre>"]
    for verb in VERBS:
        sub = verb_parser(parser, verb)
        parts.append(
            f'<h2 id="{verb}">glslkit {verb}</h2><pre>{html.escape(sub.format_help())}</pre>'
        )
    nav = " · ".join(f'<a href="#{v}">{v}</a>' for v in VERBS)
    return (
        "<!doctype html><meta charset='utf-8'><title>glslkit CLI reference</title>"
        "<style>body{font-family:sans-serif;max-width:60em;margin:auto}pre{white-space:pre-wrap}"
        f"</style><p>{nav} · <a href='glslkit.html'>API</a></p>" + "".join(parts)
    )


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "build/docs")
    pages = build(out)
    print(f"wrote {len(pages)} pages to {out}/ (open {out}/glslkit.html)")
