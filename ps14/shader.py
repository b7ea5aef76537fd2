"""The assembled shader: :class:`Shader`, :func:`assemble`, :func:`disassemble`.

A :class:`Shader` wraps a parsed :class:`~ps14.tree.ParsedListing`, normally one that passed validation.
It converts to and from D3D9 bytecode and prints as canonical assembly text.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ps14.diagnostics import Diagnostic, ShaderError
from ps14.options import DEFAULT_OPTIONS, LanguageOptions
from ps14.parse import parse, parse_preprocessed
from ps14.preprocess import Defines, SourceMap
from ps14.tree import ParsedListing, format_program


@dataclass(frozen=True)
class Shader:
    """A ps.1.x (1.1-1.4) program ready to encode or run.

    Attributes
    ----------
    program: the parsed statements with their positions.
    diagnostics: validation problems, when it was assembled with ``validate=False`` (else empty).
    options: the language choices it was assembled with (the lowering of a ps.1.1-1.3 listing
        reads ``texcoord_alpha``).
    """

    program: ParsedListing
    diagnostics: tuple[Diagnostic, ...] = field(default=(), compare=False)
    options: LanguageOptions = field(default=DEFAULT_OPTIONS, compare=False)

    @property
    def valid(self) -> bool:
        return not self.diagnostics

    @property
    def filename(self) -> str:
        return self.program.filename

    def to_bytecode(self) -> bytes:
        """The D3D9 token stream as little-endian DWORDs, as Microsoft's assembler writes it."""
        from ps14 import bytecode

        return bytecode.to_bytes(bytecode.encode(self.program))

    def to_tokens(self) -> list[int]:
        from ps14 import bytecode

        return bytecode.encode(self.program)

    @classmethod
    def from_bytecode(cls, data: bytes | str | Sequence[int], validate: bool = True,
                      filename: str = "<bytecode>") -> Shader:
        """Decode bytes, hex text or DWORDs; validate the result unless ``validate=False``."""
        from ps14 import bytecode

        program = bytecode.decode(data, filename=filename)
        return _finish(program, validate, DEFAULT_OPTIONS)

    def __str__(self) -> str:
        return format_program(self.program)


def _finish(program: ParsedListing, validate: bool, options: LanguageOptions, text: bool = False) -> Shader:
    """The :class:`Shader` of ``program``; ShaderError when it breaks a rule and ``validate``, or
    when it was assembled from ``text`` and breaks a rule the assembler enforces even with
    validation skipped (:data:`ps14.validation.ASSEMBLER_CODES`). Decoded bytecode is taken as it is."""
    from ps14.validation import assembler_errors, validate_program

    diags = validate_program(program, options)
    if diags and validate:
        raise ShaderError(diags)
    refused = assembler_errors(diags) if text else []
    if refused:
        raise ShaderError(refused)
    return Shader(program, tuple(diags), options)


def assemble(text: str, filename: str | None = None, validate: bool = True,
             options: LanguageOptions = DEFAULT_OPTIONS, *, defines: Defines | None = None,
             include_dirs: Sequence[str | os.PathLike[str]] = ()) -> Shader:
    """Parse and validate a ps.1.x (1.1-1.4) listing.

    Parameters
    ----------
    text: the listing. One with ``#`` directives (or with ``defines``) runs through the C
        preprocessor first (:mod:`ps14.preprocess`), as Microsoft's assembler does.
    filename: the name used in diagnostics (``<string>`` if omitted); ``#include "..."`` looks
        beside it.
    validate: with ``False``, a program that parses but breaks validation rules is still returned
        (with its diagnostics attached), as Microsoft's assembler encodes it with validation skipped;
        a register number outside the version's register file (``r5`` in ps.1.3) is refused even
        then, as D3DAssemble refuses it (:data:`ps14.validation.ASSEMBLER_CODES`).
    options: language choices, see ``ps14.options``.
    defines: macros defined before the first line, ``{"NAME": "value"}`` (``D3D_SHADER_MACRO``).
    include_dirs: folders ``#include`` searches, in order.

    Raises
    ------
    ShaderError: carrying every diagnostic, at the original file and line.
    ArgumentError: ``text`` is not a string (bytecode goes to :func:`disassemble` or :func:`load_shader`).
    """
    if not isinstance(text, str):
        from ps14.diagnostics import ArgumentError

        hint = ("for D3D9 bytecode use ps14.disassemble(data), or ps14.load_shader(path) for a file"
                if isinstance(text, (bytes, bytearray, memoryview)) else "e.g. ps14.assemble('ps.1.4\\nmov r0, v0')")
        raise ArgumentError(f"assemble takes the listing as text, not {type(text).__name__}; {hint}")
    program = parse(text, filename or "<string>", options, defines=defines, include_dirs=include_dirs)
    return _finish(program, validate, options, text=True)


def assemble_preprocessed(source_map: SourceMap, validate: bool = True,
                          options: LanguageOptions = DEFAULT_OPTIONS) -> Shader:
    """Assemble text that is already preprocessed (an effect's ``asm { }`` block), its diagnostics
    mapped back through ``source_map``."""
    return _finish(parse_preprocessed(source_map, options), validate, options, text=True)


def load_shader(path: str | Path, validate: bool = True, *, defines: Defines | None = None,
                include_dirs: Sequence[str | os.PathLike[str]] = ()) -> Shader:
    """Read a listing (``.psh`` text) or bytecode (binary, or hex text) from a file.

    ``defines`` and ``include_dirs`` go to the preprocessor. An effect file's pass is loaded with
    :func:`ps14.load_effect` (``.select(technique, pass).require_shader()``).
    """
    from ps14 import bytecode
    from ps14.diagnostics import InputError, read_bytes

    p = Path(path)
    if p.suffix.lower() == ".fx":
        raise InputError(f"{p}: an effect file; ps14.load_effect({str(p)!r}).select(technique, pass) gives its "
                         "passes' shaders")
    data = read_bytes(p)
    if bytecode.looks_like_bytecode(data):
        program = bytecode.decode(data, filename=str(p))
        return _finish(program, validate, DEFAULT_OPTIONS)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{p}: neither a ps.1.x listing (not UTF-8 text) nor D3D9 bytecode") from None
    if "\x00" in text:
        raise InputError(f"{p}: neither a ps.1.x listing (text with NUL bytes) nor D3D9 bytecode")
    return assemble(text, str(p), validate, defines=defines, include_dirs=include_dirs)


def disassemble(data: bytes | str | Sequence[int]) -> str:
    """Bytecode (bytes, hex text or DWORDs) -> canonical assembly text that ``ps14 check`` accepts."""
    from ps14 import bytecode

    return format_program(bytecode.decode(data))
