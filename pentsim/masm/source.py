"""Listing files to text: what the assembler accepts as source, and what it says otherwise.

MASM reads bytes: a string in `DB 'é'` is the bytes of the file. pentsim reads a listing
as Latin-1 so that every byte stays one character and the bytes come out unchanged. Around
that, it accepts what editors write (a UTF-8 byte-order mark; UTF-16, converted to UTF-8
first, with or without its mark) and refuses what is not a listing with a message: a
directory, a binary file (a short escaped excerpt, never raw bytes on the terminal).
Text after `END` is ignored, as MASM ignores it, with a warning.
"""

from __future__ import annotations

import re
from pathlib import Path

from pentsim.masm.errors import MasmError, SourceLoc

_UTF8_BOM = b"\xef\xbb\xbf"
_UTF16_BOMS = {b"\xff\xfe": "utf-16-le", b"\xfe\xff": "utf-16-be"}
_SNIFF = 4096  # bytes looked at to tell text from binary and UTF-16 without a mark
_EXCERPT = 16  # bytes of a binary file shown in the message
_CONTROL = bytes(c for c in range(32) if chr(c) not in "\t\n\r\f\v") + b"\x7f"
_END = re.compile(r"[ \t]*END(?:[ \t]+[A-Za-z_@$?][\w@$?]*)?[ \t]*(?:;.*)?", re.IGNORECASE)


def examine(path: Path, loc: SourceLoc | None = None) -> tuple[Path, str]:
    """The resolved path, and 'file', 'directory' or 'missing'; a name no file can have (a
    NUL byte in it, longer than the system allows) is a MasmError at `loc`, not an
    OSError or a ValueError."""
    try:
        kind = "directory" if path.is_dir() else "file" if path.is_file() else "missing"
        return path.resolve(), kind
    except (OSError, ValueError) as e:
        reason = getattr(e, "strerror", None) or "no file can have that name"
        raise MasmError(f"cannot read {shown_name(path)}: {reason}", loc) from None


def shown_name(path: str | Path) -> str:
    """A file name as a message shows it: escaped if it holds unprintable characters, cut
    short if it is very long."""
    name = str(path)
    if not name.isprintable():
        name = ascii(name)[1:-1]
    return name if len(name) <= 120 else name[:117] + "..."


def read_listing(path: str | Path) -> str:
    """The text of the listing at `path`; anything else is a MasmError saying what it is."""
    p = Path(path)
    if examine(p)[1] == "directory":
        raise MasmError(f"{shown_name(path)} is a directory, not a listing",
                        hint="give the .asm file inside it")
    try:
        data = p.read_bytes()
    except OSError as e:
        raise MasmError(f"cannot read {shown_name(path)}: {e.strerror}") from None
    return decode(data, str(path))


def decode(data: bytes, path: str) -> str:
    """Bytes of a listing as text: one character per byte (Latin-1), after a UTF-8 mark is
    dropped and UTF-16 converted to UTF-8; binary data is an error."""
    if data.startswith(_UTF8_BOM):
        data = data[len(_UTF8_BOM):]
    encoding = _UTF16_BOMS.get(data[:2]) or _utf16_without_mark(data[:_SNIFF])
    if encoding is not None:
        try:
            text = data.decode(encoding).removeprefix("\ufeff")
        except UnicodeDecodeError:
            raise MasmError(f"{path} looks like UTF-16 ({encoding}) but does not decode as it",
                            hint="save the listing as ASCII, Latin-1 or UTF-8") from None
        data = text.encode("utf-8")
    head = data[:_SNIFF]
    if b"\0" in head or sum(head.count(c) for c in _CONTROL) > len(head) // 10:
        raise MasmError(f"{path} is not a text file (it starts {data[:_EXCERPT]!r})",
                        hint="pentsim reads MASM source: ASCII, Latin-1 or UTF-8 text")
    text = data.decode("latin-1")
    nul = text.find("\0")
    if nul >= 0:  # further in than the sniffed head: say where
        start = text.rfind("\n", 0, nul) + 1
        end = text.find("\n", nul)
        loc = SourceLoc(path, text.count("\n", 0, nul) + 1, nul - start + 1,
                        text[start:end if end >= 0 else len(text)])
        raise MasmError("a NUL byte is not MASM text", loc)
    return text


def _utf16_without_mark(head: bytes) -> str | None:
    """UTF-16 without a byte-order mark: ASCII text with a NUL beside every character."""
    if len(head) < 4:
        return None
    even, odd = head[0::2], head[1::2]
    if odd.count(0) > 0.9 * len(odd) and even.count(0) < 0.1 * len(even):
        return "utf-16-le"
    if even.count(0) > 0.9 * len(even) and odd.count(0) < 0.1 * len(odd):
        return "utf-16-be"
    return None


def cut_after_end(text: str) -> tuple[str, int | None]:
    """`text` up to and including its END line, and the line number of the first
    statement after it (None when nothing but blank lines and comments follows)."""
    lines = text.splitlines(keepends=True)
    for n, line in enumerate(lines):
        if _END.fullmatch(line.rstrip("\r\n")):
            for k in range(n + 1, len(lines)):
                rest = lines[k].strip()
                if rest and not rest.startswith(";"):
                    return "".join(lines[:n + 1]), k + 1
            return text, None
    return text, None
