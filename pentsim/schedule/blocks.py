"""Basic blocks as the scheduler sees them: runs of instructions it may reorder.

A block is a run of consecutive instructions that control enters only at the top and
leaves only at the bottom, and whose source lines can be permuted without changing what
anything else in the listing means. So a block ends

* after a control transfer (Jcc, JMP, CALL, RET, LOOP, JECXZ), which stays last;
* before a code label (anything may jump there) and at a PROC boundary;
* where the region (`; PMMX-BEGIN` / `; PMMX-END`) or the source file changes: an
  instruction never moves across a region marker or out of an INCLUDEd fragment;
* at any source line between two instructions that is more than a comment: an equate
  (`x = 2` changes later lines), data, ALIGN, an INCLUDE, a label.

An instruction on the same line as its label cannot move without the label, so it forms a
block of its own. A fragment INCLUDEd twice gives two blocks with the same source lines
(`Block.key`); they must be scheduled alike, since one text serves both.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from pentsim.isa.table import spec
from pentsim.masm import ast
from pentsim.masm.parser import parse_file
from pentsim.masm.program import Instr, Program
from pentsim.schedule.access import TERMINATORS


@dataclass(frozen=True, slots=True)
class Block:
    start: int  # index of its first instruction in program.instructions
    end: int  # one past its last
    path: str  # the source file its lines are in
    lines: tuple[int, ...]  # the source line of each instruction, in order
    regions: tuple[str, ...]
    terminated: bool  # the last instruction is a control transfer and stays last

    @property
    def key(self) -> tuple[str, tuple[int, ...]]:
        """What identifies the block's text: one key for every INCLUDE of a fragment."""
        return str(Path(self.path).resolve()), self.lines

    @property
    def size(self) -> int:
        return self.end - self.start

    @property
    def movable(self) -> int:
        """Instructions that may change place (a final control transfer may not)."""
        return self.size - 1 if self.terminated else self.size


@dataclass(frozen=True, slots=True)
class SourceLines:
    """Per file: the lines holding a statement other than an instruction, and the lines
    holding an instruction and a label together."""

    barriers: frozenset[int]
    labelled: frozenset[int]


@cache
def _source_lines(resolved: str) -> SourceLines:
    statements = parse_file(resolved)
    instruction_lines = {s.loc.line for s in statements if isinstance(s, ast.Instruction)}
    barriers = {_line(s) for s in statements if not isinstance(s, ast.Instruction)}
    return SourceLines(frozenset(barriers), frozenset(barriers & instruction_lines))


def _line(statement: ast.Statement) -> int:
    return statement.loc.line  # type: ignore[union-attr]


def source_lines(path: str) -> SourceLines:
    return _source_lines(str(Path(path).resolve()))


def find_blocks(program: Program) -> list[Block]:
    """Every basic block of the program, in address order (blocks of one instruction too)."""
    _source_lines.cache_clear()  # listings may have changed on disk since the last call
    labels = {s.value for s in program.symbols.values() if s.kind == "code"}
    labels |= {p.start for p in program.procs.values()}
    proc_ends = {p.end for p in program.procs.values()}
    blocks: list[Block] = []
    run: list[Instr] = []
    for instr in program.instructions:
        if run and _breaks(run[-1], instr, labels, proc_ends):
            blocks.append(_block(run))
            run = []
        run.append(instr)
    if run:
        blocks.append(_block(run))
    return blocks


def _breaks(prev: Instr, instr: Instr, labels: set[int], proc_ends: set[int]) -> bool:
    """Whether a block boundary lies between two consecutive instructions."""
    if spec(prev.mnemonic).kind in TERMINATORS or instr.address in labels:
        return True
    if prev.next_address != instr.address or instr.address in proc_ends:
        return True
    if prev.loc.path != instr.loc.path or prev.regions != instr.regions or \
            prev.proc != instr.proc:
        return True
    if instr.loc.line <= prev.loc.line:
        return True
    lines = source_lines(instr.loc.path)
    if prev.loc.line in lines.labelled or instr.loc.line in lines.labelled:
        return True
    return any(prev.loc.line < b < instr.loc.line for b in lines.barriers)


def _block(run: list[Instr]) -> Block:
    first, last = run[0], run[-1]
    return Block(first.index, last.index + 1, first.loc.path,
                 tuple(i.loc.line for i in run), first.regions,
                 spec(last.mnemonic).kind in TERMINATORS)


def group_instances(blocks: Iterable[Block]) -> dict[tuple, list[Block]]:
    """Blocks by source text: a fragment INCLUDEd twice has two instances of each block."""
    groups: dict[tuple, list[Block]] = {}
    for b in blocks:
        groups.setdefault(b.key, []).append(b)
    return groups
