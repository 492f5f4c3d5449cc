"""The command-line options that say how a listing is called, shared by every command that
runs one (`run`, `report`, `schedule`, `diff`): the entry, registers and memory to set
first, cdecl arguments, and the step limit; the CPU to time on; and turning what the user
typed into values."""

from __future__ import annotations

import argparse

from pentsim.exec.machine import DEFAULT_MAX_STEPS
from pentsim.masm.errors import PentsimError
from pentsim.timing.cpu import CPUS
from pentsim.workload import Workload


def add_input_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--entry", metavar="NAME", help="procedure or label to call (default: "
                   "END's entry, else the first PROC)")
    p.add_argument("--set", action="append", default=[], metavar="REG=VALUE",
                   help="set a register first (eax=5, mm0=0x00ff00ff); repeatable")
    p.add_argument("--mem", action="append", default=[], metavar="SYMBOL=HEX",
                   help="write bytes at a data symbol first (x='00 00 20 40'); repeatable")
    p.add_argument("--arg", action="append", default=[], metavar="VALUE",
                   help="push a 32-bit argument for a cdecl entry (first is [esp+4])")
    p.add_argument("--max-steps", type=int, default=DEFAULT_MAX_STEPS, metavar="N",
                   help=f"stop after N instructions (default {DEFAULT_MAX_STEPS:,})")


def add_cpu_argument(p: argparse.ArgumentParser, what: str = "the CPU description to time "
                     "on") -> None:
    """`--cpu`, with the choices of the CPU registry (`pentsim.timing.cpu.CPUS`)."""
    p.add_argument("--cpu", choices=sorted(CPUS), default="p55c",
                   help=f"{what}: " + "; ".join(f"{d.name}: {d.title}" for d in CPUS.values())
                   + " (default p55c)")


def number(text: str) -> int:
    """An integer as a user types it: 42, -1, 0x2A, 2Ah (MASM), 0b101."""
    t = text.strip().replace("_", "")
    try:
        if t.lower().endswith("h") and t[:1].isdigit():
            return int(t[:-1], 16)
        return int(t, 0)
    except ValueError:
        raise PentsimError(f"{text!r} is not a number (write 42, -1, 0x2A or 2Ah)") from None


def _assignments(items: list[str], what: str) -> dict[str, str]:
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise PentsimError(f"--{what} wants NAME=VALUE, got {item!r}")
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


def workload_from_args(args: argparse.Namespace) -> Workload:
    """The Workload (entry and inputs) the options describe."""
    regs, memory, call_args = parse_inputs(args)
    return Workload(args.entry, tuple(call_args), regs, memory, max_steps=args.max_steps)
