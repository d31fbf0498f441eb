"""Every public name of glslkit is documented: each module names its API in `__all__`, each
exported class and function has a docstring, and so has each public method, property,
classmethod and staticmethod a glslkit class defines. No `__all__` re-exports a typing,
collections or pathlib helper."""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import inspect
import types
from functools import cached_property
from typing import Any

import glslkit

MODULES = ("meshes", "scene", "testing", "pipeline", "life", "images", "errors", "live", "batch",
           "layout")  # fmt: skip
DUNDERS = ("__getitem__", "__setitem__", "__call__")  # the public dunders that need a word
HELPERS = {"annotations", "Any", "Callable", "Iterable", "Iterator", "Mapping", "Optional",
           "Path", "PurePath", "Sequence", "TYPE_CHECKING", "Union"}  # fmt: skip
HELPER_MODULES = ("__future__", "abc", "collections", "collections.abc", "pathlib", "types",
                  "typing")  # fmt: skip


def _modules() -> dict[str, types.ModuleType]:
    mods = {"glslkit": glslkit}
    for sub in MODULES:
        mod = getattr(glslkit, sub, None)
        if not isinstance(mod, types.ModuleType):
            mod = importlib.import_module(f"glslkit.{sub}")
        mods[f"glslkit.{sub}"] = mod
    return mods


def _exports(mod: types.ModuleType) -> list[tuple[str, Any]]:
    """(name, object) for each name of `__all__`; without one, every public name (so a module
    that lacks it is still checked, and named by its own test)."""
    names = getattr(mod, "__all__", None)
    if names is None:
        names = [n for n in vars(mod) if not n.startswith("_")]
    return [(name, getattr(mod, name)) for name in names]


def _helpers() -> set[int]:
    """The helpers the standard library's typing, collections and pathlib modules hold (not
    plain values such as their TYPE_CHECKING = False, which a glslkit constant may equal)."""
    plain = (bool, int, float, str, bytes, tuple, frozenset, dict, list, type(None))
    ids = set()
    for name in HELPER_MODULES:
        ids |= {id(obj) for key, obj in vars(importlib.import_module(name)).items()
                if not key.startswith("__") and not isinstance(obj, plain)}  # fmt: skip
    return ids


def _ours(obj: Any) -> bool:
    return (getattr(obj, "__module__", None) or "").startswith("glslkit")


def _documented(doc: str | None) -> bool:
    return bool((doc or "").strip())


def _own_class_doc(cls: type) -> str | None:
    """The class's own docstring: not a base's (an Exception subclass without one would show
    Exception's), nor the 'Name(field: type, ...)' line @dataclass writes in its place."""
    doc = vars(cls).get("__doc__")
    if doc and dataclasses.is_dataclass(cls):
        with contextlib.suppress(TypeError, ValueError):
            if doc == cls.__name__ + str(inspect.signature(cls)).replace(" -> None", ""):
                return None
    return doc


def _function(member: Any) -> Any:
    """The function that carries a class member's docstring, or None for a plain attribute."""
    if isinstance(member, property):
        return member.fget
    if isinstance(member, cached_property):
        return member.func
    if isinstance(member, (classmethod, staticmethod)):
        return member.__func__
    if isinstance(member, types.FunctionType):
        return member
    return None


def _public(name: str) -> bool:
    return not name.startswith("_") or name in DUNDERS


def _undocumented_members(qual: str, cls: type, seen: set[tuple[int, str]]) -> list[str]:
    """`qual`'s public members without a docstring: its own, and those it inherits from glslkit
    bases (each named once, by where it is defined); object's, Exception's and the methods
    dataclasses generate are not glslkit's to document."""
    missing = []
    for base in cls.__mro__:
        if not _ours(base):
            continue
        below = cls.__mro__[: cls.__mro__.index(base)]
        for name, member in vars(base).items():
            if not _public(name) or any(name in vars(b) for b in below):
                continue  # private, or overridden lower down (checked there)
            func = _function(member)
            if func is None or not _ours(func) or (id(base), name) in seen:
                continue  # a constant, generated, not glslkit's, or reported already
            seen.add((id(base), name))
            if not _documented(func.__doc__):
                where = qual if base is cls else f"{base.__module__}.{base.__qualname__}"
                missing.append(f"{where}.{name}" + ("" if base is cls else f" (in {qual})"))
    return missing


def test_every_public_module_has_an_all():
    lacking = [name for name, mod in _modules().items() if "__all__" not in vars(mod)]
    assert lacking == [], f"modules without __all__: {', '.join(lacking)}"


def test_every_exported_name_is_glslkits_own():
    foreign, helpers = [], _helpers()
    for mname, mod in _modules().items():
        for name, obj in _exports(mod):
            if name in HELPERS:
                foreign.append(f"{mname}.{name}")
            elif isinstance(obj, types.ModuleType):
                if not obj.__name__.startswith("glslkit"):
                    foreign.append(f"{mname}.{name} (module {obj.__name__})")
            elif inspect.isclass(obj) or inspect.isroutine(obj):
                if not _ours(obj):
                    foreign.append(f"{mname}.{name} (from {obj.__module__})")
            elif id(obj) in helpers:  # a constant of glslkit's own, not the standard library's
                foreign.append(f"{mname}.{name} ({type(obj).__module__}.{type(obj).__name__})")
    assert foreign == [], "__all__ exports names glslkit does not define:\n  " + "\n  ".join(
        foreign
    )


def test_every_exported_class_and_function_is_documented():
    missing: list[str] = []
    seen: set[int] = set()
    members: set[tuple[int, str]] = set()
    for mname, mod in _modules().items():
        if "__all__" not in vars(mod):
            missing.append(f"{mname}.__all__")
        for name, obj in _exports(mod):
            if not (inspect.isclass(obj) or inspect.isfunction(obj)) or not _ours(obj):
                continue
            if id(obj) in seen:  # exported twice (glslkit.Mesh is glslkit.meshes.Mesh)
                continue
            seen.add(id(obj))
            qual = f"{mname}.{name}"
            own_doc = _own_class_doc(obj) if inspect.isclass(obj) else obj.__doc__
            if not _documented(own_doc):
                missing.append(qual)
            if inspect.isclass(obj):
                missing += _undocumented_members(qual, obj, members)
    assert missing == [], f"{len(missing)} public names without a docstring:\n  " + "\n  ".join(
        missing
    )
