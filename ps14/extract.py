"""Shader listings embedded in program source: C, C++, C#, Java and similar.

Engines of the period kept their ps.1.x listings in the code, as string literals handed to
``D3DXAssembleShader`` (``"ps.1.4\\n" "texld r0, t0\\n" ...``) or in ``asm { }`` blocks of effect
text. :func:`find_listings` finds both: adjacent string literals are joined as the compiler joins
them (also across ``+`` between literals, as C# and Java write it) and unescaped; a joined string, or
an ``asm { }`` block outside strings and comments, is a listing when it holds a pixel-shader version
(``ps.1.4``, ``ps_1_1``, ...). MSVC ``_asm``/``__asm`` blocks are x86 assembly and are not taken.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_VERSION = re.compile(r"\bps[._][0-9]+[._][0-9]+\b", re.I)
_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "\\": "\\", '"': '"', "'": "'", "a": "\a", "b": "\b",
            "f": "\f", "v": "\v", "?": "?"}


@dataclass(frozen=True)
class Found:
    """A listing found in a source file: its text and the 1-based line where it starts."""

    text: str
    line: int
    kind: str  # "string" or "asm"


def _unescape(body: str) -> str:
    out: list[str] = []
    i = 0
    while i < len(body):
        c = body[i]
        if c != "\\" or i + 1 >= len(body):
            out.append(c)
            i += 1
            continue
        e = body[i + 1]
        if e == "x":
            m = re.match(r"[0-9A-Fa-f]{1,2}", body[i + 2:])
            if m:
                out.append(chr(int(m.group(0), 16)))
                i += 2 + m.end()
                continue
        if e in "01234567":
            m = re.match(r"[0-7]{1,3}", body[i + 1:])
            assert m is not None
            out.append(chr(int(m.group(0), 8)))
            i += 1 + m.end()
            continue
        if e == "\n":  # a backslash-newline inside a literal continues it
            i += 2
            continue
        out.append(_ESCAPES.get(e, e))
        i += 2
    return "".join(out)


def find_listings(source: str) -> list[Found]:
    """Every ps.x.x listing in ``source`` (see the module docstring), in order."""
    found: list[Found] = []
    group: list[str] = []
    group_line = 0
    joinable = False  # only blanks, comments or '+' since the last literal
    i, n, line = 0, len(source), 1

    def flush() -> None:
        nonlocal group
        if group:
            text = "".join(group)
            if _VERSION.search(text):
                inner = [f for f in find_listings(text) if f.kind == "asm"] if re.search(r"\basm\s*\{", text) else []
                if inner:  # effect text in a string: its asm blocks are the listings
                    found.extend(Found(f.text, group_line + f.line - 1, "asm") for f in inner)
                else:
                    found.append(Found(text, group_line, "string"))
        group = []

    while i < n:
        c = source[i]
        if c == "\n":
            line += 1
            i += 1
            continue
        if c in " \t\r\f\v":
            i += 1
            continue
        if source.startswith("//", i):
            j = source.find("\n", i)
            i = n if j < 0 else j
            continue
        if source.startswith("/*", i):
            j = source.find("*/", i + 2)
            j = n if j < 0 else j + 2
            line += source.count("\n", i, j)
            i = j
            continue
        verbatim = c == "@" and source.startswith('@"', i)
        raw = re.match(r'(?:u8|u|U|L)?R"([^(\s]{0,16})\(', source[i:i + 24])
        prefix = re.match(r'(?:u8|u|U|L)"', source[i:i + 3])
        if raw:
            delim = ")" + raw.group(1) + '"'
            start = i + raw.end()
            j = source.find(delim, start)
            j = n if j < 0 else j
            body = source[start:j]
            end = min(n, j + len(delim))
        elif verbatim:
            j = i + 2
            while j < n:
                if source[j] == '"':
                    if source.startswith('""', j):
                        j += 2
                        continue
                    break
                j += 1
            body = source[i + 2:j].replace('""', '"')
            end = j + 1
        elif c == '"' or prefix:
            start = i + (prefix.end() if prefix else 1)
            j = start
            while j < n and source[j] not in '"\n':
                j += 2 if source[j] == "\\" else 1
            body = _unescape(source[start:j])
            end = j + 1
        else:
            body = None
            end = i
        if body is not None:
            if not (group and joinable):
                flush()
                group_line = line
            group.append(body)
            line += source.count("\n", i, end)
            i = end
            joinable = True
            continue
        if c == "'":
            j = i + 1
            while j < n and source[j] not in "'\n":
                j += 2 if source[j] == "\\" else 1
            i = j + 1
            joinable = False
            continue
        if c == "+" and joinable:
            i += 1
            continue
        m = re.match(r"asm\s*\{", source[i:i + 64]) if (i == 0 or not (source[i - 1].isalnum()
                                                                          or source[i - 1] == "_")) else None
        if m:
            flush()
            open_at = i + m.end() - 1
            depth, j = 0, open_at
            while j < n:
                if source[j] == "{":
                    depth += 1
                elif source[j] == "}":
                    depth -= 1
                    if depth == 0:
                        break
                j += 1
            body = source[open_at + 1:j]
            if _VERSION.search(body):
                lead = len(body) - len(body.lstrip("\n\r \t"))
                first = line + source.count("\n", i, open_at + 1 + lead)
                found.append(Found(_dedent(body.strip("\n")), first, "asm"))
            line += source.count("\n", i, j + 1)
            i = j + 1
            joinable = False
            continue
        flush()
        joinable = False
        i += 1
    flush()
    return found


def _dedent(text: str) -> str:
    lines = text.split("\n")
    indents = [len(s) - len(s.lstrip()) for s in lines if s.strip()]
    cut = min(indents) if indents else 0
    return "\n".join(s[cut:] for s in lines).rstrip() + "\n"


__all__ = ["Found", "find_listings"]
