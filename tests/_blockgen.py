"""Hypothesis strategies for random GLSL block declarations (used by the layout property tests)."""

from __future__ import annotations

from dataclasses import dataclass

from hypothesis import strategies as st

SCALARS = ["float", "int", "uint", "bool", "double"]
VECTORS = [f"{p}vec{n}" for p in ("", "i", "u", "b", "d") for n in (2, 3, 4)]
MATRICES = [f"mat{c}" for c in (2, 3, 4)] + [
    f"mat{c}x{r}" for c in (2, 3, 4) for r in (2, 3, 4) if c != r
]
MATRICES += [f"d{m}" for m in MATRICES]
BASIC = SCALARS + VECTORS + MATRICES


@dataclass
class Member:
    type: str
    name: str
    dims: tuple[int, ...]
    row_major: bool | None


@dataclass
class Struct:
    name: str
    members: list[Member]


def _decl(m: Member) -> str:
    q = ""
    if m.row_major is not None:
        q = "layout(row_major) " if m.row_major else "layout(column_major) "
    return f"{q}{m.type} {m.name}{''.join(f'[{d}]' for d in m.dims)};"


@st.composite
def member(draw, name: str, types: list[str], in_block: bool = True) -> Member:
    t = draw(st.sampled_from(types))
    dims = tuple(draw(st.lists(st.integers(1, 3), max_size=2)))
    # GLSL takes row_major/column_major on block members only, not on struct members
    is_matrix = t.lstrip("d").startswith("mat")
    rm = draw(st.sampled_from([None, True, False])) if is_matrix and in_block else None
    return Member(t, name, dims, rm)


@st.composite
def block_source(draw, index: int, kind: str, std: str) -> tuple[str, str]:
    """(declarations, a use of the block that keeps it active)."""
    structs: list[Struct] = []
    for s in range(draw(st.integers(0, 2))):
        inner_types = BASIC + [x.name for x in structs]
        n = draw(st.integers(1, 4))
        structs.append(
            Struct(f"S{index}_{s}", [draw(member(f"f{i}", inner_types, False)) for i in range(n)])
        )
    types = BASIC + [s.name for s in structs]
    members = [draw(member(f"m{index}_{i}", types)) for i in range(draw(st.integers(1, 6)))]
    instance = draw(st.booleans())
    text = "".join(
        f"struct {s.name} {{ {' '.join(_decl(m) for m in s.members)} }};\n" for s in structs
    )
    name = f"B{index}"
    inst = f" b{index}" if instance else ""
    text += f"layout({std}) {kind} {name} {{ {' '.join(_decl(m) for m in members)} }}{inst};\n"
    # Reach the first basic member through structs and arrays, compare it with T(0).
    path = f"b{index}." if instance else ""
    m: Member | Struct = members[0]
    by_name = {s.name: s for s in structs}
    while True:
        path += m.name + "".join("[0]" for _ in m.dims)
        if m.type in by_name:
            m = by_name[m.type].members[0]
            path += "."
            continue
        break
    use = f"if ({path} != {m.type}(0)) k += 1.0;"
    if kind == "buffer":
        # Mesa drops unread buffer variables: read every member by comparing it with a twin block.
        twin = f"T{index}"
        text += (
            f"layout({std}) buffer {twin} {{ {' '.join(_decl(m) for m in members)} }} t{index};\n"
        )
        prefix = f"b{index}." if instance else ""
        use = " ".join(
            f"if ({prefix}{m.name} != t{index}.{m.name}) k += {j + 1}.0 * k + 1.0;"
            for j, m in enumerate(members)
        )
    return text, use
