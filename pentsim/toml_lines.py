"""Where each key of a TOML file is written, so a message about a value can name its line.

`tomllib` returns plain dicts without positions. This reads the text again, line by line,
and records the line of every table header and every `key = value`, under the key's full
path with array-of-tables indices filled in: `("runs", 0, "regions", "(whole run)",
"clocks")`. It reads only what a parse needs to know where a key is (headers, dotted and
quoted keys, the array-of-tables count); `tomllib` has already checked that the file is TOML.
"""

from __future__ import annotations

import re

Path = tuple[str | int, ...]

_KEY_PART = re.compile(r'\s*("(?:[^"\\]|\\.)*"|\'[^\']*\'|[A-Za-z0-9_-]+)\s*')
_HEADER = re.compile(r"\s*(\[\[?)(.*?)\]\]?\s*(#.*)?$")


def key_lines(text: str) -> dict[Path, int]:
    """The 1-based line where each table and key is defined."""
    lines: dict[Path, int] = {}
    arrays: dict[Path, int] = {}  # array-of-tables path -> how many elements so far
    table: Path = ()
    in_multiline = None  # the closing quotes of a multi-line string being skipped
    for number, line in enumerate(text.splitlines(), 1):
        if in_multiline is not None:
            if in_multiline in line:
                in_multiline = None
            continue
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        header = _HEADER.match(line) if stripped.startswith("[") else None
        if header is not None:
            parts = _split_key(header.group(2))
            if parts is None:
                continue
            path = _resolve(tuple(parts), arrays)
            if header.group(1) == "[[":
                plain = tuple(parts)
                arrays[plain] = arrays.get(plain, 0) + 1
                path = _resolve(plain, arrays)
            table = path
            lines.setdefault(table, number)
            continue
        key, sep, value = _split_assignment(line)
        if not sep:
            continue
        parts = _split_key(key)
        if parts is None:
            continue
        lines.setdefault(table + tuple(parts), number)
        for quotes in ('"""', "'''"):
            if value.count(quotes) == 1:
                in_multiline = quotes
    return lines


def line_of(lines: dict[Path, int], path: Path) -> int | None:
    """The line of `path`, or of the nearest table around it that the file spells out."""
    for n in range(len(path), 0, -1):
        if path[:n] in lines:
            return lines[path[:n]]
    return None


def _resolve(parts: tuple[str, ...], arrays: dict[Path, int]) -> Path:
    """A header's path with the index of the last element of every array of tables in it."""
    out: list[str | int] = []
    for k in range(len(parts)):
        out.append(parts[k])
        count = arrays.get(parts[:k + 1])
        if count:
            out.append(count - 1)
    return tuple(out)


def _split_assignment(line: str) -> tuple[str, str, str]:
    """`key`, `=`, `value` of a `key = value` line, the `=` found outside quotes."""
    quote = None
    for k, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch == "=":
            return line[:k], "=", line[k + 1:]
    return line, "", ""


def _split_key(text: str) -> list[str] | None:
    """`a."b c".d` as ['a', 'b c', 'd']; None if it is not a key."""
    parts, at = [], 0
    while True:
        m = _KEY_PART.match(text, at)
        if m is None:
            return None
        token = m.group(1)
        parts.append(token[1:-1] if token[0] in "\"'" else token)
        at = m.end()
        if at >= len(text):
            return parts
        if text[at] != ".":
            return None
        at += 1
