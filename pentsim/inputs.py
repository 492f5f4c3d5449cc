"""The command-line options that say how a listing is called, shared by every command that
runs one (`run`, `report`, `schedule`, `diff`): the entry, registers and memory to set
first, cdecl arguments, and the step limit; the CPU to time on; and turning what the user
typed into values.

Values are checked before any work starts: numbers in every spelling a user of MASM or C
writes, `NAME=VALUE` items with both halves, counts of at least 1, `--mem` bytes that fit
the symbol they name; and the fix for argparse's habit of reading a negative hexadecimal
value (`--arg -0x10`) as an unknown option. A value out of range is a message that says the
range; it is never cut to fit (registers and arguments are checked where they are set,
`set_register` and `Machine.call`).
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable, Sequence

from pentsim.exec.machine import DEFAULT_MAX_STEPS
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Program
from pentsim.timing.cpu import CPUS
from pentsim.workload import Workload

# a value that starts with '-' but is a number, in any spelling `number` accepts
_NEGATIVE = re.compile(r"-(0[xXbBoO][0-9a-fA-F_]+|[0-9][0-9a-fA-F_]*[hH]?)$")


def add_input_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--entry", metavar="NAME", help="procedure or label to call (default: "
                   "END's entry, else the first PROC)")
    p.add_argument("--set", action="append", default=[], metavar="REG=VALUE",
                   help="set a register first (eax=5, mm0=0x00ff00ff); repeatable")
    p.add_argument("--mem", action="append", default=[], metavar="SYMBOL=HEX",
                   help="write bytes at a data symbol first (x='00 00 20 40'); repeatable")
    p.add_argument("--arg", action="append", default=[], metavar="VALUE",
                   help="push a 32-bit argument for a cdecl entry (first is [esp+4])")
    p.add_argument("--max-steps", type=at_least(1, DEFAULT_MAX_STEPS),
                   default=DEFAULT_MAX_STEPS, metavar="N",
                   help=f"stop after N instructions (default {DEFAULT_MAX_STEPS:,})")


ENGINES = ("batched", "scalar")  # the functional engines: pentsim/exec/batch.py, the interpreter


def add_cpu_argument(p: argparse.ArgumentParser, what: str = "the CPU description to time "
                     "on") -> None:
    """`--cpu`, with the choices of the CPU registry (`pentsim.timing.cpu.CPUS`)."""
    p.add_argument("--cpu", choices=sorted(CPUS), default="p55c",
                   help=f"{what}: " + "; ".join(f"{d.name}: {d.title}" for d in CPUS.values())
                   + " (default p55c)")


def number(text: str) -> int:
    """An integer as a user types it: 42, -1, 0x2A, 2Ah (MASM), -10h, 0b101."""
    t = text.strip().replace("_", "")
    try:
        if t.lower().endswith("h") and t.lstrip("+-")[:1].isdigit():
            sign = -1 if t.startswith("-") else 1
            return sign * int(t.lstrip("+-")[:-1], 16)
        return int(t, 0)
    except ValueError:
        raise PentsimError(f"{text!r} is not a number (write 42, -1, 0x2A or 2Ah)") from None


def _assignments(items: list[str], what: str) -> dict[str, str]:
    """`NAME=VALUE` items as a dict; a missing name, '=' or value is an error."""
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise PentsimError(f"--{what} wants NAME=VALUE, got {item!r}")
        if not value.strip():
            raise PentsimError(f"--{what} {item}: the value after '=' is missing")
        out[name.strip()] = value.strip()
    return out


def parse_inputs(args: argparse.Namespace) -> tuple[dict, dict, list[int]]:
    """(registers, memory, cdecl arguments) from --set, --mem and --arg."""
    regs = {k: number(v) for k, v in _assignments(args.set, "set").items()}
    memory = {}
    for name, value in _assignments(args.mem, "mem").items():
        try:
            memory[name] = bytes.fromhex(value)
        except ValueError:
            raise PentsimError(f"--mem {name}=… wants hex bytes such as '00 00 20 40'") from None
    return regs, memory, [number(a) for a in args.arg]


def memory_fitting(program: Program, memory: dict[str, bytes]) -> dict[str, bytes]:
    """`--mem` values checked against the symbols they name: bytes past the end of a data
    symbol's definition would overwrite its neighbours, so they are refused."""
    symbols = {s.name.lower(): s for s in program.symbols.values() if s.kind == "data"}
    for name, data in memory.items():
        symbol = symbols.get(name.lower())
        if symbol is not None and symbol.length and len(data) > symbol.length:
            raise PentsimError(f"--mem {name}: {len(data)} bytes, but {symbol.name} holds "
                               f"{symbol.length}", "write at most that many; the bytes after "
                               "it belong to the next symbol")
    return memory


def workload_from_args(args: argparse.Namespace) -> Workload:
    """The Workload (entry and inputs) the options describe."""
    regs, memory, call_args = parse_inputs(args)
    return Workload(args.entry, tuple(call_args), regs, memory, max_steps=args.max_steps)


def whole_number(text: str, option: str, low: int, high: int) -> int:
    """A decimal option value in low..high (render and scene sizes, counts, seeds); anything
    else is a PentsimError naming the option and the range."""
    if not text.strip().isdigit() or not low <= int(text) <= high:
        raise PentsimError(f"{option} {text!r}: a whole number {low}..{high}")
    return int(text)


def at_least(low: int, default: int | None = None) -> Callable[[str], int]:
    """An argparse `type` for a whole number `low` or more."""
    def parse(text: str) -> int:
        try:
            value = number(text)
        except PentsimError as e:
            raise argparse.ArgumentTypeError(e.message) from None
        if value < low:
            shown = f" (default {default:,})" if default is not None else ""
            raise argparse.ArgumentTypeError(f"{text} is too small: give {low} or more{shown}")
        return value
    parse.__name__ = f"number {low} or more"
    return parse


def negative_values_attached(argv: Sequence[str]) -> list[str]:
    """`--opt -0x10` as `--opt=-0x10`, so argparse takes the value instead of reading it as
    an option. argparse itself accepts only decimal negatives after an option."""
    out: list[str] = []
    for token in argv:
        if out and out[-1].startswith("--") and "=" not in out[-1] and _NEGATIVE.match(token):
            out[-1] += f"={token}"
        else:
            out.append(token)
    return out
