"""Errors in a listing, reported the way a compiler reports them.

Every mistake in a user's listing becomes a `MasmError` that knows where it is, so the CLI
can print `file:line:col: message`, the source line, a caret under the column, and what was
expected, and never a Python traceback.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class SourceLoc:
    """A position in a listing: file, 1-based line and column, and the text of that line."""

    path: str
    line: int
    column: int
    text: str = ""

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}"


class PentsimError(Exception):
    """Base of every error that is the user's to fix (bad listing, bad run, bad option)."""

    def __init__(self, message: str, hint: str = ""):
        super().__init__(message)
        self.message = message
        self.hint = hint

    def __str__(self) -> str:
        return self.render()

    def render(self) -> str:
        return f"error: {self.message}" + (f"\n  {self.hint}" if self.hint else "")


class MasmError(PentsimError):
    """A listing the assembler cannot accept, with its location and a hint."""

    def __init__(self, message: str, loc: SourceLoc | None = None, hint: str = ""):
        super().__init__(message, hint)
        self.loc = loc

    def render(self) -> str:
        """The full report: `file:line:col: error: message`, the line, a caret, the hint."""
        if self.loc is None:
            head = f"error: {self.message}"
            return head + (f"\n  {self.hint}" if self.hint else "")
        lines = [f"{self.loc}: error: {self.message}"]
        if self.loc.text:
            source, caret_col = excerpt(self.loc.text.rstrip("\r\n"), self.loc.column)
            lines += [f"    {source}", "    " + " " * caret_col + "^"]
        if self.hint:
            lines.append(f"  {self.hint}")
        return "\n".join(lines)


EXCERPT_WIDTH = 100  # characters of a source line shown under an error


def excerpt(text: str, column: int, width: int = EXCERPT_WIDTH) -> tuple[str, int]:
    """A source line as an error shows it, and where its caret goes (0-based).

    Tabs are expanded; characters that are not printable (a binary file, a stray control
    character) are shown escaped, never sent raw to the terminal; a line longer than
    `width` is cut to a window around the column, marked with '…'."""
    shown, caret, length = [], 0, 0
    for k, ch in enumerate(text):
        if k == column - 1:
            caret = length
        if ch == "\t":
            ch = " " * (8 - length % 8)
        elif not ch.isprintable():
            ch = ascii(ch)[1:-1]
        shown.append(ch)
        length += len(ch)
    line = "".join(shown)
    if column - 1 >= len(text):
        caret = len(line) + column - 1 - len(text)
    if len(line) <= width:
        return line, caret
    start = max(0, min(caret - width // 2, len(line) - width))
    cut = line[start:start + width]
    head, tail = ("…" if start else ""), ("…" if start + width < len(line) else "")
    return head + cut + tail, caret - start + len(head)


def close_matches(word: str, candidates: Iterable[str], n: int = 3) -> list[str]:
    """Up to `n` candidates that look like `word` (case-insensitive), best first."""
    by_lower = {c.lower(): c for c in candidates}
    found = difflib.get_close_matches(word.lower(), list(by_lower), n=n, cutoff=0.6)
    return [by_lower[f] for f in found]


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """A 'did you mean' hint, or '' when nothing is close."""
    matches = close_matches(word, candidates)
    return f"did you mean {', '.join(matches)}?" if matches else ""
