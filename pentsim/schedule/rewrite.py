"""A schedule as text and as a program: the listing's files with lines permuted, and the
same change applied to the laid-out Program so it can be run without re-assembling.

In the text, the instruction lines of a block trade places; comment lines, blank lines
and everything else stay where they are (a block's lines are separated by nothing but
comments, `blocks.py` makes sure). A line keeps its own comment, so comments travel with
the instruction they describe, and a line that changed place or register is marked at its
end: `; moved from line 57`, `; renamed MM0 to MM5` (a mark from an earlier schedule on
that line is replaced). Line endings and the file's encoding are kept.

The program version permutes `Program.instructions` inside each block and lays the block
out again from its first address; since renaming keeps every length, nothing outside the
block moves. The scheduler re-assembles the text at the end and checks that it gives
exactly this program.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from pentsim.masm.program import Instr, Program
from pentsim.schedule.blocks import Block
from pentsim.schedule.rename import Rename, rename_text

_MOVED = re.compile(r";\s*moved from line (\d+)")
_RENAMED = re.compile(r"[;,]\s*renamed \w+ to \w+\s*(,|$)")
_MARK = re.compile(r"\s*; (?:moved from line \d+|renamed \w+ to \w+)(?:, renamed \w+ to \w+)*"
                   r"\s*$")


@dataclass(frozen=True)
class BlockChange:
    """A new order for one block (all its instances), with its renames."""

    blocks: tuple[Block, ...]  # the instances; the first is the one that was timed
    order: tuple[int, ...]  # slot k of the block now holds its instruction at position order[k]
    renames: tuple[Rename, ...]
    instrs: tuple[Instr, ...]  # the first instance's instructions, renamed, by position
    estimate: tuple[int, int]  # clocks of one execution before and after (block timer)

    @property
    def block(self) -> Block:
        return self.blocks[0]

    @property
    def moved(self) -> int:
        return sum(k != p for k, p in enumerate(self.order))

    def renamed_at(self, position: int) -> list[Rename]:
        return [r for r in self.renames if position in r.positions]


def moved_from(line: str) -> int | None:
    """The line a scheduled line says it came from (`; moved from line N`), if it says."""
    m = _MOVED.search(line)
    return int(m.group(1)) if m else None


def renamed_mark(line: str) -> bool:
    """Whether the line carries a `; renamed R to S` mark."""
    return _RENAMED.search(line) is not None


def read_lines(path: str | Path) -> list[str]:
    """The file's lines with their line endings, as the assembler reads it (latin-1)."""
    with open(path, encoding="latin-1", newline="") as f:
        return f.read().splitlines(keepends=True)


def _mark(line: str, notes: Sequence[str]) -> str:
    body = line.rstrip("\r\n")
    ending = line[len(body):]
    body = _MARK.sub("", body).rstrip()
    return f"{body}  ; {', '.join(notes)}{ending}"


def rewrite(changes: Iterable[BlockChange]) -> dict[str, str]:
    """The new text of every file a change touches, by the path the program knows it by."""
    files: dict[str, list[str]] = {}
    for change in changes:
        block = change.block
        lines = files.setdefault(block.path, read_lines(block.path))
        original = {n: lines[n - 1] for n in block.lines}
        for k, p in enumerate(change.order):
            text = original[block.lines[p]]
            notes = [f"moved from line {block.lines[p]}"] if p != k else []
            for r in change.renamed_at(p):
                text = rename_text(text, r.old, r.new)
                notes.append(f"renamed {r.old.upper()} to {r.new.upper()}")
            lines[block.lines[k] - 1] = _mark(text, notes) if notes else text
    return {path: "".join(lines) for path, lines in files.items()}


def apply(program: Program, changes: Iterable[BlockChange]) -> Program:
    """`program` with every change made to every instance of its block."""
    instrs = list(program.instructions)
    code = {s.name: bytearray(s.data) for s in program.segments if s.is_code}
    for change in changes:
        for block in change.blocks:
            own = program.instructions[block.start:block.end]
            address = own[0].address
            for k, p in enumerate(change.order):
                source = own[p]
                if change.renamed_at(p):
                    timed = change.instrs[p]
                    source = replace(source, operands=timed.operands, encoding=timed.encoding,
                                     text=timed.text)
                placed = replace(source, index=block.start + k, address=address)
                instrs[block.start + k] = placed
                _poke(program, code, address, placed.encoding)
                address += placed.length
    segments = [replace(s, data=code[s.name]) if s.name in code else s for s in program.segments]
    return replace(program, instructions=instrs, segments=segments)


def _poke(program: Program, code: dict[str, bytearray], address: int, data: bytes) -> None:
    for s in program.segments:
        if s.is_code and s.base <= address < s.end:
            offset = address - s.base
            code[s.name][offset:offset + len(data)] = data
            return


def write_tree(program: Program, texts: Mapping[str, str], folder: Path) -> Path:
    """Write every file of `program` below `folder`, in the layout they have among
    themselves (so INCLUDEs still find each other), with `texts` replacing the changed
    ones; returns where the main listing went."""
    paths = {p: Path(p).resolve() for p in dict.fromkeys([program.path, *program.files])}
    root = Path(_common_parent(paths.values()))
    changed = {Path(p).resolve(): text for p, text in texts.items()}
    for given, resolved in paths.items():
        target = folder / resolved.relative_to(root)
        target.parent.mkdir(parents=True, exist_ok=True)
        text = changed.get(resolved)
        with open(target, "w", encoding="latin-1", newline="") as f:
            f.write(text if text is not None else "".join(read_lines(given)))
    return folder / paths[program.path].relative_to(root)


def _common_parent(paths: Iterable[Path]) -> str:
    return os.path.commonpath([str(p.parent) for p in paths])
