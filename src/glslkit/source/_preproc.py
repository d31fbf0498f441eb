"""Just enough of the GLSL preprocessor to know which lines a stage compiles. No GL.

glslkit must decide some things before the driver sees the text: which `#include`s to
expand, which declarations a stage has, which guard a block of a guard-style file belongs
to. Conditions are evaluated three-valued: True, False, or None when they depend on
something only the driver knows (an extension macro, a function-like macro). Unknown
counts as "maybe": an include under it is expanded if it exists, and a declaration under
it is read.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

Tri = bool | None
UNKNOWN = object()  # a macro whose value glslkit cannot know (defined under an unknown branch)
FUNCTION = object()  # a function-like macro: defined, but not expanded here

_TOKEN = re.compile(
    r"\s*(?:(0[xX][0-9a-fA-F]+|\d+)[uU]?|([A-Za-z_]\w*)|(<<|>>|<=|>=|==|!=|&&|\|\||[-+*/%<>!~&^|()?:,]))"
)


class _Expr:
    """A Pratt parser over one #if expression; values are int or None (unknown)."""

    BINARY = {
        "||": 1, "&&": 2, "|": 3, "^": 4, "&": 5, "==": 6, "!=": 6,
        "<": 7, ">": 7, "<=": 7, ">=": 7, "<<": 8, ">>": 8, "+": 9, "-": 9, "*": 10, "/": 10, "%": 10,
    }  # fmt: skip

    def __init__(self, text: str, macros: Mapping[str, object], depth: int = 0):
        self.tokens = self._tokens(text, macros, depth)
        self.i = 0

    @staticmethod
    def _tokens(text: str, macros: Mapping[str, object], depth: int) -> list[object]:
        out: list[object] = []
        pos = 0
        raw: list[tuple[str, str]] = []
        while pos < len(text):
            if text[pos:].strip() == "":
                break
            m = _TOKEN.match(text, pos)
            if not m:
                return [None]  # something this parser does not read: unknown
            pos = m.end()
            if m.group(1):
                raw.append(("num", m.group(1)))
            elif m.group(2):
                raw.append(("id", m.group(2)))
            else:
                raw.append(("op", m.group(3)))
        k = 0
        while k < len(raw):
            kind, tok = raw[k]
            if kind == "id" and tok == "defined":
                # defined NAME or defined ( NAME )
                j = k + 1
                paren = j < len(raw) and raw[j] == ("op", "(")
                if paren:
                    j += 1
                if j >= len(raw) or raw[j][0] != "id":
                    return [None]
                name = raw[j][1]
                if paren:
                    j += 1
                    if j >= len(raw) or raw[j] != ("op", ")"):
                        return [None]
                value = macros.get(name)
                out.append(None if value is UNKNOWN else int(name in macros))
                k = j + 1
                continue
            if kind == "num":
                out.append(_int(tok))
            elif kind == "id":
                value = macros.get(tok)
                if value is None or value is UNKNOWN or value is FUNCTION or depth > 16:
                    out.append(None)  # undefined here: only the driver knows (GL_ARB_..., ...)
                else:
                    sub = _Expr(str(value), macros, depth + 1)
                    v = sub.parse() if sub.tokens else None
                    out.append(v)
            else:
                out.append(tok)
            k += 1
        return out

    def peek(self) -> object:
        return self.tokens[self.i] if self.i < len(self.tokens) else "<end>"

    def take(self) -> object:
        tok = self.peek()
        self.i += 1
        return tok

    def parse(self) -> int | None:
        try:
            value = self.expr(0)
        except (IndexError, ValueError, ZeroDivisionError, TypeError):
            return None
        return value if self.peek() == "<end>" else None

    def expr(self, power: int) -> int | None:
        left = self.unary()
        while True:
            op = self.peek()
            if op == "?" and power == 0:
                self.take()
                a = self.expr(0)
                if self.take() != ":":
                    raise ValueError
                b = self.expr(0)
                left = None if left is None else (a if left else b)
                continue
            if not isinstance(op, str) or op not in self.BINARY or self.BINARY[op] <= power:
                return left
            self.take()
            right = self.expr(self.BINARY[op])
            left = self.apply(op, left, right)

    def unary(self) -> int | None:
        tok = self.take()
        if tok == "(":
            v = self.expr(0)
            if self.take() != ")":
                raise ValueError
            return v
        if tok in ("!", "~", "-", "+"):
            v = self.unary()
            if v is None:
                return None
            return {"!": int(not v), "~": ~v, "-": -v, "+": v}[tok]
        if tok is None or isinstance(tok, int):
            return tok
        raise ValueError

    @staticmethod
    def apply(op: str, a: int | None, b: int | None) -> int | None:
        if op == "&&":
            if a == 0 or b == 0:
                return 0
            return None if a is None or b is None else 1
        if op == "||":
            if (a is not None and a != 0) or (b is not None and b != 0):
                return 1
            return None if a is None or b is None else 0
        if a is None or b is None:
            return None
        if op in ("/", "%") and b == 0:
            return None
        return int(
            {
                "|": lambda: a | b, "^": lambda: a ^ b, "&": lambda: a & b, "==": lambda: a == b,
                "!=": lambda: a != b, "<": lambda: a < b, ">": lambda: a > b, "<=": lambda: a <= b,
                ">=": lambda: a >= b, "<<": lambda: a << min(b, 64), ">>": lambda: a >> min(b, 64),
                "+": lambda: a + b, "-": lambda: a - b, "*": lambda: a * b,
                "/": lambda: int(a / b), "%": lambda: a - int(a / b) * b,
            }[op]()
        )  # fmt: skip


def _int(tok: str) -> int | None:
    try:
        if tok[:2].lower() == "0x":
            return int(tok, 16)
        return int(tok, 8) if tok.startswith("0") and len(tok) > 1 else int(tok)
    except ValueError:
        return None


def evaluate(expr: str, macros: Mapping[str, object]) -> Tri:
    """An #if expression: True, False, or None when it depends on what glslkit cannot know."""
    e = _Expr(expr, macros)
    if not e.tokens:
        return None
    v = e.parse()
    return None if v is None else bool(v)


def _and(a: Tri, b: Tri) -> Tri:
    if a is False or b is False:
        return False
    return None if a is None or b is None else True


class Conditions:
    """The #if stack and macro table as lines go by; `active` says whether a line compiles."""

    def __init__(self, macros: Mapping[str, object] | None = None):
        self.macros: dict[str, object] = dict(macros or {})
        # Each frame: (this branch active, some branch taken) - both three-valued
        self.stack: list[tuple[Tri, Tri]] = []

    @property
    def active(self) -> Tri:
        out: Tri = True
        for branch, _ in self.stack:
            out = _and(out, branch)
        return out

    def feed(self, name: str, rest: str) -> bool:
        """Apply one directive; True when it was a conditional or macro directive."""
        if name in ("ifdef", "ifndef"):
            word = rest.split()[0] if rest.split() else ""
            value = self.macros.get(word)
            known: Tri = None if value is UNKNOWN else (word in self.macros)
            branch: Tri = known if name == "ifdef" or known is None else not known
            self.stack.append((branch, branch))
            return True
        if name == "if":
            branch = evaluate(rest, self.macros)
            self.stack.append((branch, branch))
            return True
        if name == "elif" and self.stack:
            _, taken = self.stack[-1]
            cond = evaluate(rest, self.macros)
            if taken is True:
                branch = False
            elif taken is False:
                branch = cond
            else:
                branch = False if cond is False else None
            if taken is True or branch is True:
                now: Tri = True
            elif taken is None or branch is None:
                now = None
            else:
                now = False
            self.stack[-1] = (branch, now)
            return True
        if name == "else" and self.stack:
            _, taken = self.stack[-1]
            branch = None if taken is None else not taken
            self.stack[-1] = (branch, True)
            return True
        if name == "endif" and self.stack:
            self.stack.pop()
            return True
        if name in ("define", "undef"):
            on = self.active
            if on is False or not rest:
                return True
            m = re.match(r"([A-Za-z_]\w*)(\()?\s*(.*)$", rest)
            if not m:
                return True
            macro = m.group(1)
            if name == "undef":
                if on is True:
                    self.macros.pop(macro, None)
                else:
                    self.macros[macro] = UNKNOWN
            elif on is None:
                self.macros[macro] = UNKNOWN
            else:
                self.macros[macro] = FUNCTION if m.group(2) else m.group(3).strip()
            return True
        return False


def predefined(version: str) -> dict[str, object]:
    """What every GLSL compiler defines for a `#version`: GL_core_profile for desktop GLSL,
    GL_ES for GLSL ES (100, 300 es, 310 es, 320 es)."""
    parts = version.split()
    number = parts[0] if parts else "400"
    es = number == "100" or parts[1:] == ["es"]
    profile = {"GL_ES": "1"} if es else {"GL_core_profile": "1"}
    if parts[1:] == ["compatibility"]:
        profile["GL_compatibility_profile"] = "1"
    return {"__VERSION__": number, **profile, "__LINE__": UNKNOWN, "__FILE__": UNKNOWN}


def driver_macros(version: str, text: str) -> dict[str, object]:
    """predefined(version), and every other GL_* word of `text` as UNKNOWN: the driver's
    extension macros (GL_ARB_gpu_shader5, GL_FRAGMENT_PRECISION_HIGH...) are perhaps defined,
    so a branch on one is neither kept nor dropped for sure."""
    macros = predefined(version)
    for word in set(re.findall(r"\bGL_\w+", text)) - _PROFILE_WORDS:  # those say what they are
        macros.setdefault(word, UNKNOWN)
    return macros


_PROFILE_WORDS = {"GL_ES", "GL_core_profile", "GL_compatibility_profile"}  # as predefined() says
