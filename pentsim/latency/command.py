"""The `pentsim latency` command: L and T of instruction forms on a CPU model, or a model
against a measured InstLatX86 file."""

from __future__ import annotations

import argparse

from pentsim.inputs import add_cpu_argument
from pentsim.isa.mnemonics import FAMILY
from pentsim.latency import instlat
from pentsim.latency.bench import bench_for, measure
from pentsim.latency.forms import parse_form, table_forms
from pentsim.masm.errors import PentsimError
from pentsim.timing import Options


def add_parser(commands) -> None:
    p = commands.add_parser(
        "latency", help="latency and throughput of instruction forms on a CPU model",
        description="Time instruction forms the way the InstLatX86 tool measures them: a "
                    "dependent chain for the latency L and independent copies for the "
                    "reciprocal throughput T, each unrolled twice as long a second time so "
                    "that the harness cancels. Forms are written as text: 'ADD r32, r32', "
                    "'PMULLW mm, mm', 'FADD st, st(i)', 'MOV r32, [m32]'.")
    p.add_argument("forms", nargs="*", metavar="FORM", help="instruction forms to time")
    p.add_argument("--all", action="store_true",
                   help="every form of the instruction table (about 800; a few minutes)")
    add_cpu_argument(p)
    p.add_argument("--compare", metavar="FILE",
                   help="time every line of an InstLatX86 file and print model against "
                        "measured (about a minute)")
    p.set_defaults(handler=_latency)


def _latency(args: argparse.Namespace) -> int:
    options = Options(cpu=args.cpu)
    if args.compare:
        lines = instlat.compare(instlat.read(args.compare), options)
        print(instlat.report(lines, args.cpu))
        return 0
    if args.all:
        forms = [f for f in table_forms()
                 if options.description.has_mmx or FAMILY[f.mnemonic] != "mmx"]
    elif args.forms:
        forms = [parse_form(text) for text in args.forms]
    else:
        raise PentsimError("pentsim latency needs a FORM, --all or --compare FILE",
                           "for example: pentsim latency 'ADD r32, r32' 'PMULLW mm, mm'")
    print(f"{'form':<28} {'L':>7} {'T':>7}   ({args.cpu.upper()} model, clocks)")
    for form in forms:
        try:
            result = measure(bench_for(form), options)
        except PentsimError as e:
            print(f"{str(form):<28} {'':>7} {'':>7}   not timed: {e.message.splitlines()[0]}")
            continue
        lat = f"{result.latency:7.2f}" if result.latency is not None else "      -"
        print(f"{str(form):<28} {lat} {result.throughput:7.2f}")
    return 0
