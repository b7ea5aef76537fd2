"""The C preprocessor that Microsoft's assembler runs before it reads a listing, with a map back.

``D3DXAssembleShader``, ``psa.exe`` and ``fxc /D /I`` run a C preprocessor over a listing first:
``#define`` (object- and function-like), ``#undef``, ``#include "..."`` / ``<...>``,
``#if``/``#ifdef``/``#ifndef``/``#elif``/``#else``/``#endif`` with ``defined()`` and integer
expressions, ``#line`` and ``#error``. The preprocessing itself is pcpp's (a maintained pure-Python C99
preprocessor, https://github.com/ned14/pcpp); this module feeds it, collects its errors as
:class:`~ps14.diagnostics.Diagnostic` values, and rebuilds the output line by line from pcpp's tokens
so that every output character knows the file, line and column it came from. Diagnostics about the
preprocessed text are then mapped back (:meth:`SourceMap.remap`): the caret sits on the original text,
in the included file, with the include chain.

ps.1.4 listings use ``;`` comments, which C does not know: in a listing they are blanked before pcpp
reads it (an apostrophe or ``/*`` in a comment must not start a C literal or a block comment), and
put back at the end of their line in the output, where ``; Stages:`` headers are read from.

A listing without any directive and without ``defines`` is not preprocessed at all
(:func:`needs_preprocessing`): its positions are the text's own.
"""

from __future__ import annotations

import bisect
import copy
import io
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from ps14.diagnostics import Diagnostic, ShaderError

#: Macro definitions: ``{"NAME": "value"}``; ``None`` or ``""`` defines the name as empty (``-D NAME``
#: defines it as 1, as C compilers do, see :func:`parse_define`).
Defines = Mapping[str, "str | int | float | None"]

_DIRECTIVE_RE = re.compile(r"^[ \t]*#", re.M)
_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def needs_preprocessing(text: str, defines: Defines | None = None) -> bool:
    """Whether ``text`` has a ``#`` directive line (or macros are given): else it is used as written."""
    return bool(defines) or _DIRECTIVE_RE.search(text) is not None


def parse_define(item: str) -> tuple[str, str]:
    """``"NAME=VALUE"`` -> ``("NAME", "VALUE")``; ``"NAME"`` -> ``("NAME", "1")`` as ``cc -D`` does.

    Raises
    ------
    ValueError: when NAME is not an identifier.
    """
    name, sep, value = item.partition("=")
    name = name.strip()
    if not _NAME_RE.fullmatch(name):
        raise ValueError(f"-D {item}: the macro name must be an identifier (letters, digits, _), got {name!r}")
    return name, value if sep else "1"


def blank_semicolon_comments(text: str) -> tuple[str, dict[int, int]]:
    """Blank what follows each ``;`` comment's ``;``; returns the text and ``{line index: column of ';'}``.

    The ``;`` itself stays, as a token that marks where the comment was. A ``/* */`` comment keeps its
    meaning inside a ``;`` comment, as in Microsoft's assembler, whose C preprocessor reads the
    listing before the assembler sees the ``;``; a ``;`` inside ``//`` or ``/* */`` is that comment's.
    """
    out: list[str] = []
    where: dict[int, int] = {}
    in_block = False
    for n, line in enumerate(text.split("\n")):
        chars = list(line)
        i, in_semi = 0, False
        while i < len(chars):
            if in_block:
                end = line.find("*/", i)
                if end < 0:
                    break
                in_block, i = False, end + 2
                continue
            if line.startswith("/*", i):
                in_block, i = True, i + 2
                continue
            if not in_semi and line.startswith("//", i):
                break
            if in_semi:
                chars[i] = " "
            elif line[i] == ";":
                in_semi = True
                where[n] = i
            i += 1
        out.append("".join(chars))
    return "\n".join(out), where


@dataclass(frozen=True)
class LineOrigin:
    """Where one line of preprocessed text came from.

    Attributes
    ----------
    filename: the file as it is shown in diagnostics.
    line: its 1-based line there (after ``#line``).
    text: that line's original text, for the caret display.
    starts, ends: for each character of the output line, the 1-based original column it came from
        and the (exclusive) end column of the original text it stands for (a macro's expansion stands
        for the whole invocation).
    chain: the ``#include`` lines that led to the file, innermost first, as ``(filename, line)``.
    """

    filename: str
    line: int
    text: str
    starts: tuple[int, ...]
    ends: tuple[int, ...]
    chain: tuple[tuple[str, int], ...] = ()

    def columns(self, col: int, end_col: int) -> tuple[int, int]:
        """The original span of the output span ``[col, end_col)`` (1-based)."""
        if not self.starts:
            return col, end_col
        n = len(self.starts)
        end_of_line = len(self.text.rstrip()) + 1
        start = self.starts[col - 1] if 0 < col <= n else end_of_line
        last = end_col - 2
        end = self.ends[last] if 0 <= last < n and end_col > col else start + 1
        return start, max(end, start + 1)


@dataclass(frozen=True)
class SourceMap:
    """Preprocessed text and, for each of its lines, its :class:`LineOrigin`.

    Attributes
    ----------
    text: the preprocessed listing (one line per original line that produced output).
    lines: the origin of each line of ``text``.
    filename: the name of the main file.
    """

    text: str
    lines: tuple[LineOrigin, ...]
    filename: str
    includes: tuple[str, ...] = field(default=())

    def remap(self, diagnostics: Iterable[Diagnostic]) -> list[Diagnostic]:
        """Diagnostics about :attr:`text` -> the same diagnostics at the original file, line and column."""
        out = []
        for d in diagnostics:
            if d.filename != self.filename or not 0 < d.line <= len(self.lines):
                out.append(d)
                continue
            o = self.lines[d.line - 1]
            col, end = o.columns(d.col, d.end_col)
            out.append(replace(d, filename=o.filename, line=o.line, col=col, end_col=end, source_line=o.text,
                               included_from=o.chain))
        return out


def _make_preprocessor() -> Any:
    """A pcpp Preprocessor subclass that reports to a list instead of stderr (built on first use)."""
    import pcpp
    from pcpp.parser import Action, OutputDirective

    class _Pre(pcpp.Preprocessor):
        def __init__(self, blank: bool) -> None:
            super().__init__()
            self.blank = blank
            self.problems: list[tuple[str, str, str, int, int]] = []  # code, message, source, line, col
            self.texts: dict[str, str] = {}
            self.blanked: dict[str, str] = {}
            self.comment_cols: dict[str, dict[int, int]] = {}
            self.parents: dict[str, tuple[str, int]] = {}
            self.line_directives: dict[str, list[tuple[int, int, str | None]]] = {}
            self.line_directive = None
            # Token sources stay the absolute paths the texts are kept under (pcpp shortens them).
            self.rewrite_paths: list[tuple[str, str]] = []

        def on_error(self, file: str, line: int, msg: str) -> None:
            # pcpp's messages quote the expression; a huge one is cut so that the line stays readable.
            self.problems.append(("P130", msg if len(msg) <= 200 else msg[:200] + "...", file, line, 0))

        def on_file_open(self, is_system_include: bool, includepath: str) -> Any:
            with open(includepath, "rb") as fh:  # OSError (not found) makes pcpp try the next folder
                data = fh.read()
            try:
                text = data.decode("utf-8")
            except UnicodeDecodeError as err:
                where = self.lastdirective
                self.problems.append(("P132", f"cannot include {includepath}: not UTF-8 text (byte {err.start})",
                                      where.source, where.lineno, 0))
                return io.StringIO("")
            text = text.removeprefix("\ufeff")
            self.register(includepath, text)
            where = self.lastdirective
            if where is not None:
                self.parents[includepath] = (where.source, where.lineno)
            return io.StringIO(self.blanked[includepath])

        def register(self, key: str, text: str) -> None:
            self.texts[key] = text
            if self.blank:
                blanked, cols = blank_semicolon_comments(text)
            else:
                blanked, cols = text, {}
            self.blanked[key] = blanked
            self.comment_cols[key] = cols

        def on_include_not_found(self, is_malformed: bool, is_system_include: bool, curdir: str,
                                 includepath: str) -> Any:
            where = self.lastdirective
            if is_malformed:
                msg = f"malformed #include {includepath}; write #include \"file\" or #include <file>"
            else:
                dirs = [p for p in self.path if p] or ["(none)"]
                kind = "<...> searches only the -I folders" if is_system_include else \
                    "\"...\" searches the including file's folder, then the -I folders"
                msg = f"#include file '{includepath}' not found ({kind}: {', '.join(dirs)})"
            self.problems.append(("P132", msg, where.source, where.lineno, 0))
            raise OutputDirective(Action.IgnoreAndRemove)

        def on_directive_handle(self, directive: Any, toks: Any, ifpassthru: bool, precedingtoks: Any) -> Any:
            # pcpp indexes the first argument of these without checking that there is one.
            self.lastdirective = directive
            if not any(t.type not in self.t_WS for t in toks) and directive.value in _NEEDS_ARGUMENT:
                self.problems.append(("P130", f"#{directive.value} needs {_NEEDS_ARGUMENT[directive.value]}",
                                      directive.source, directive.lineno, 0))
                if directive.value in ("if", "elif", "ifdef", "ifndef"):
                    # Keep the #if/#endif nesting: the branch counts as false (or the name as undefined).
                    filler = copy.copy(directive)
                    filler.type, filler.value = ((self.t_INTEGER, "0") if directive.value in ("if", "elif")
                                                 else (self.t_ID, "__ps14_no_name__"))
                    toks.append(filler)
                    return True
                raise OutputDirective(Action.IgnoreAndRemove)
            return True

        def on_directive_unknown(self, directive: Any, toks: Any, ifpassthru: bool, precedingtoks: Any) -> Any:
            name = directive.value
            text = "".join(t.value for t in toks).strip()
            if name == "error":
                self.problems.append(("P131", f"#error {text}".rstrip(), directive.source, directive.lineno,
                                      precedingtoks[0].lexpos if precedingtoks else directive.lexpos))
                return True
            if name == "line":
                m = re.fullmatch(r'(\d{1,9})(?:\s+"([^"]*)")?', text)
                if not m:
                    self.problems.append(("P130", f"#line takes a line number and an optional \"file name\", "
                                          f"got {text[:40]!r}", directive.source, directive.lineno, 0))
                    return True
                self.line_directives.setdefault(directive.source, []).append(
                    (directive.lineno, int(m.group(1)), m.group(2)))
                return True
            if name in ("pragma", "warning"):
                return True  # pragmas are hints a C preprocessor may ignore; #warning does not stop assembly
            self.problems.append(("P133", f"unknown preprocessor directive '#{name}'; the directives are "
                                  "#define #undef #include #if #ifdef #ifndef #elif #else #endif #line #error",
                                  directive.source, directive.lineno, 0))
            return True

        def on_comment(self, tok: Any) -> Any:
            return None

    return _Pre


_PRE_CLASS: Any = None
#: Directives that need an argument, and what it is, for the message when there is none.
_NEEDS_ARGUMENT = {"define": "a macro name", "undef": "a macro name", "include": "a \"file\" or <file>",
                   "if": "an expression", "elif": "an expression", "ifdef": "a macro name",
                   "ifndef": "a macro name"}


class _Line:
    """One output line being built from tokens."""

    __slots__ = ("key", "chars", "starts", "ends", "pending", "last_end", "comment", "expanded")

    def __init__(self, key: tuple[str, int]):
        self.key = key
        self.chars: list[str] = []
        self.starts: list[int] = []
        self.ends: list[int] = []
        self.pending: list[int] = []  # output indices of expanded characters awaiting their span
        self.last_end = 1  # original column after the last unexpanded token
        self.comment = 0  # column of the line's ';' comment, 0 if none
        self.expanded = False  # a macro was expanded: later columns are mapped, not padded to match


def _display(path: str, main_key: str, main_name: str) -> str:
    if path == main_key:
        return main_name
    try:
        rel = os.path.relpath(path)
    except ValueError:  # another drive on Windows
        return path
    return path if rel.startswith("..") else rel


def preprocess(text: str, filename: str = "<string>", defines: Defines | None = None,
               include_dirs: Sequence[str | os.PathLike[str]] = (), *, semicolon_comments: bool = True,
               ) -> SourceMap:
    """Run the C preprocessor over a listing (or an effect file).

    Parameters
    ----------
    text: the file's text.
    filename: its name, for diagnostics and for finding ``#include "..."`` files beside it.
    defines: macros defined before the first line (``-D``), ``{"NAME": "value"}``.
    include_dirs: folders searched for ``#include`` files (``-I``), in order.
    semicolon_comments: ``;`` starts a comment (ps.1.x listings); ``False`` for effect files, where
        ``;`` ends HLSL statements.

    Returns
    -------
    SourceMap: the preprocessed text and where each of its lines came from.

    Raises
    ------
    ShaderError: ``#error``, a missing include, a malformed directive or macro call (codes P130-P133),
        each at its original line.
    """
    global _PRE_CLASS
    if _PRE_CLASS is None:
        _PRE_CLASS = _make_preprocessor()
    text = text.removeprefix("\ufeff")
    pre = _PRE_CLASS(semicolon_comments)
    for d in include_dirs:
        pre.add_path(str(d))
    pre.rewrite_paths = []  # add_path adds rewrites that would shorten the token sources again
    for name, value in (defines or {}).items():
        pre.define(f"{name} {'' if value is None else value}")
    main_key = os.path.abspath(filename)
    pre.register(main_key, text)
    pre.parse(pre.blanked[main_key], filename)
    tokens = []
    try:
        while True:
            tok = pre.token()
            if tok is None:
                break
            tokens.append(tok)
    except Exception as err:  # noqa: BLE001 - a fault of pcpp's on odd input is a diagnostic, not a traceback
        last = tokens[-1] if tokens else None
        where = pre.lastdirective or last
        pre.problems.append(("P130", f"the preprocessor cannot read this ({type(err).__name__}: {err})"[:200],
                             getattr(where, "source", None) or main_key, getattr(where, "lineno", 1), 0))

    # Line starts of the text pcpp lexed for each file (it strips trailing blanks from every line).
    starts_of: dict[str, list[int]] = {}

    lexed_texts: dict[str, str] = {}

    def lexed_of(source: str) -> str:
        lexed = lexed_texts.get(source)
        if lexed is None:
            lexed = lexed_texts[source] = "\n".join(x.rstrip() for x in pre.blanked.get(source, "").splitlines())
        return lexed

    def line_of(source: str, lexpos: int) -> int:
        starts = starts_of.get(source)
        if starts is None:
            starts = [0] + [m.end() for m in re.finditer("\n", lexed_of(source))]
            starts_of[source] = starts
        return bisect.bisect_right(starts, lexpos)

    def col_of(source: str, lexpos: int, line: int) -> int:
        return lexpos - starts_of[source][line - 1] + 1

    lines: dict[tuple[str, int], _Line] = {}

    def get(key: tuple[str, int]) -> _Line:
        ln = lines.get(key)
        if ln is None:
            ln = lines[key] = _Line(key)
        return ln

    def settle(ln: _Line, end_col: int) -> None:
        """Give the expanded characters since the last unexpanded token the span of the invocation."""
        if not ln.pending:
            return
        src_line = _orig_line(ln.key)
        start = ln.last_end
        while start < end_col and start - 1 < len(src_line) and src_line[start - 1] in " \t,)":
            start += 1
        end = end_col
        while end > start and end - 2 < len(src_line) and src_line[end - 2] in " \t,(":
            end -= 1
        # The ')' that closes an invocation whose arguments kept their own places is not this text's.
        while end > start and src_line[end - 2:end - 1] == ")" and \
                src_line[start - 1:end - 1].count(")") > src_line[start - 1:end - 1].count("("):
            end -= 1
            while end > start and src_line[end - 2] in " \t,":
                end -= 1
        for i in ln.pending:
            ln.starts[i], ln.ends[i] = start, max(end, start + 1)
        ln.pending.clear()

    def _orig_line(key: tuple[str, int]) -> str:
        src, n = key
        all_lines = pre.texts.get(src, "").splitlines()
        return all_lines[n - 1] if 0 < n <= len(all_lines) else ""

    ws = {*pre.t_WS, pre.t_NEWLINE, "CPP_LINECONT"}
    for tok in tokens:
        source = tok.source or main_key
        expanded = bool(getattr(tok, "expanded_from", None))
        if tok.type in ws:
            if "\n" in tok.value:
                # The line's own end (not a // comment pcpp turned into a newline, which it also does
                # for lines of a skipped #if branch) marks the line as part of the output.
                if not expanded and lexed_of(source)[tok.lexpos:tok.lexpos + 1] == "\n":
                    get((source, line_of(source, tok.lexpos)))
                continue
            if expanded:
                ln = get((source, tok.lineno))
                if ln.chars and ln.chars[-1] != " ":
                    ln.pending.append(len(ln.chars))
                    ln.chars.append(" ")
                    ln.starts.append(0)
                    ln.ends.append(0)
            continue
        if expanded:
            ln = get((source, tok.lineno))
            ln.expanded = True
            value = str(tok.value)
            at = tok.lexpos
            if (source in pre.texts and line_of(source, at) == tok.lineno
                    and lexed_of(source)[at:at + len(value)] == value):
                # A macro argument written on this line: it keeps its own place.
                col = col_of(source, at, tok.lineno)
                settle(ln, col)
                if ln.chars and ln.chars[-1] != " " and _gap_before(_orig_line(ln.key), col):
                    ln.chars.append(" ")
                    ln.starts.append(col)
                    ln.ends.append(col)
                for k, ch in enumerate(value):
                    ln.chars.append(ch)
                    ln.starts.append(col + k)
                    ln.ends.append(col + k + 1)
                ln.last_end = col + len(value)
                continue
            if ln.chars and not ln.pending and ln.chars[-1] != " " and _gap_before(_orig_line(ln.key),
                                                                                  ln.last_end + 1):
                ln.chars.append(" ")
                ln.starts.append(ln.last_end)
                ln.ends.append(ln.last_end + 1)
            for ch in str(tok.value):
                ln.pending.append(len(ln.chars))
                ln.chars.append(ch)
                ln.starts.append(0)
                ln.ends.append(0)
            continue
        line = line_of(source, tok.lexpos)
        col = col_of(source, tok.lexpos, line)
        ln = get((source, line))
        if tok.value == ";" and pre.comment_cols.get(source, {}).get(line - 1) == col - 1:
            ln.comment = len(ln.chars) + 1  # the comment is put back (from here) when the line is finished
        settle(ln, col)
        if len(ln.chars) < col - 1 and not ln.expanded:
            pad = col - 1 - len(ln.chars)
            for k in range(col - pad, col):
                ln.chars.append(" ")
                ln.starts.append(k)
                ln.ends.append(k + 1)
        elif ln.chars and ln.chars[-1] != " " and _gap_before(_orig_line(ln.key), col):
            ln.chars.append(" ")
            ln.starts.append(col)
            ln.ends.append(col)
        value = str(tok.value)
        for k, ch in enumerate(value):
            ln.chars.append(ch)
            ln.starts.append(col + k)
            ln.ends.append(col + k + 1)
        ln.last_end = col + len(value)

    out_text: list[str] = []
    origins: list[LineOrigin] = []
    chains: dict[str, tuple[tuple[str, int], ...]] = {}

    def mapped(source: str, line: int) -> tuple[str, int]:
        shown = _display(source, main_key, filename)
        best = None
        for at, number, name in pre.line_directives.get(source, ()):
            if at < line:
                best = (at, number, name)
        if best is None:
            return shown, line
        at, number, name = best
        return (name if name is not None else shown), number + (line - at - 1)

    def chain(source: str) -> tuple[tuple[str, int], ...]:
        if source not in chains:
            seen: list[tuple[str, int]] = []
            cur = source
            while cur in pre.parents and len(seen) < 64:
                parent, at = pre.parents[cur]
                seen.append(mapped(parent, at))
                cur = parent
            chains[source] = tuple(seen)
        return chains[source]

    for key, ln in lines.items():
        settle(ln, len(_orig_line(key).rstrip()) + 1)
        src, n = key
        original = _orig_line(key)
        cut: int | None = None
        if ln.comment:
            at = ln.comment - 1
            cut = original.find(";", ln.starts[at] - 1) if at < len(ln.starts) else -1
            del ln.chars[at:], ln.starts[at:], ln.ends[at:]  # the ';' token; the comment follows
            cut = cut if cut >= 0 else None
        elif semicolon_comments and ln.chars:
            slash = original.find("//", ln.last_end - 1)
            cut = slash if slash >= 0 else None
        if cut is not None:
            # A /* in the comment began a C comment that the preprocessor removed, with what follows.
            comment = original[cut:].split("/*")[0].rstrip()
            if len(ln.chars) < cut and not ln.expanded:
                pad = cut - len(ln.chars)
                for k in range(cut + 1 - pad, cut + 1):
                    ln.chars.append(" ")
                    ln.starts.append(k)
                    ln.ends.append(k + 1)
            elif ln.chars:
                ln.chars.append(" ")
                ln.starts.append(cut + 1)
                ln.ends.append(cut + 1)
            for k, ch in enumerate(comment):
                ln.chars.append(ch)
                ln.starts.append(cut + 1 + k)
                ln.ends.append(cut + 2 + k)
        if not "".join(ln.chars).strip():
            continue
        shown, number = mapped(src, n)
        out_text.append("".join(ln.chars).rstrip())
        origins.append(LineOrigin(shown, number, original, tuple(ln.starts), tuple(ln.ends), chain(src)))

    if pre.problems:
        diags = []
        for code, msg, source, line, _lexpos in pre.problems:
            source = source or main_key
            shown, number = mapped(source, line)
            src_line = pre.texts.get(source, "").splitlines()
            ltext = src_line[line - 1] if 0 < line <= len(src_line) else ""
            col = len(ltext) - len(ltext.lstrip()) + 1
            diags.append(Diagnostic(code, msg, number, col, max(col + 1, len(ltext.rstrip()) + 1), ltext, shown,
                                    included_from=chain(source)))
        raise ShaderError(sorted(diags, key=lambda d: (d.filename != filename, d.line, d.col)))
    includes = tuple(_display(k, main_key, filename) for k in pre.texts if k != main_key)
    return SourceMap("\n".join(out_text) + ("\n" if out_text else ""), tuple(origins), filename, includes)


def _gap_before(line: str, col: int) -> bool:
    """Whether the original text has a blank just before column ``col``."""
    return 1 < col <= len(line) + 1 and line[col - 2] in " \t"


__all__ = ["Defines", "LineOrigin", "SourceMap", "blank_semicolon_comments", "needs_preprocessing", "parse_define",
           "preprocess"]
