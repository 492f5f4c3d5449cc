"""The `pentsim` command: a thin layer over the API that turns user mistakes into messages.

Every subcommand calls library functions and prints what they return. An error that is the
user's to fix (a bad listing, a missing file, a fault in their program) is a `PentsimError`:
it is printed as `file:line:col: error: …` with the line and a caret, and the exit status
is 2. Only a bug in pentsim itself may show a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from pentsim import __version__
from pentsim.charts import simulator as chart_commands
from pentsim.charts.methods import add_methods_parser
from pentsim.exec.run import run
from pentsim.expect import NoExpectations, check, expectation_path
from pentsim.inputs import (
    ENGINES,
    add_cpu_argument,
    add_input_arguments,
    at_least,
    memory_fitting,
    negative_values_attached,
    parse_inputs,
)
from pentsim.latency import command as latency_command
from pentsim.masm import assemble
from pentsim.masm.errors import PentsimError
from pentsim.masm.listing import includers, listing, to_json, to_source
from pentsim.masm.source import shown_name
from pentsim.render import command as render_command
from pentsim.report import diff_command
from pentsim.report.report import timed_report
from pentsim.report.state import state_json, state_text
from pentsim.scene import command as scene_command
from pentsim.scene.chart import add_scene_chart_parser
from pentsim.schedule import command as schedule_command
from pentsim.timing import MODELS, RULES, Options

EXIT_USER_ERROR = 2


def _assembled(path: str):
    """The Program at `path`; the assembler's warnings go to stderr."""
    program = assemble(path)
    for warning in program.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    return program


def _parse(args: argparse.Namespace) -> int:
    for path in args.files:
        fragment = None
        if path.lower().endswith(".inc"):  # a fragment: show it inside a file that uses it
            users = includers(path)
            if not users:
                raise PentsimError(f"{path} is a fragment (.inc) and no .asm file beside it "
                                   "INCLUDEs it", "write a wrapper that declares what it uses "
                                   "and INCLUDEs it, then parse the wrapper")
            fragment, path = path, str(users[0])
        program = _assembled(path)
        if args.json:
            print(json.dumps(to_json(program), indent=2))
        elif args.source:
            sys.stdout.write(to_source(program))
        else:
            sys.stdout.write(listing(program, only=fragment))
    return 0


def _run(args: argparse.Namespace) -> int:
    program = _assembled(args.file)
    regs, memory, call_args = parse_inputs(args)
    memory = memory_fitting(program, memory)
    result = run(program, args.entry, regs=regs, memory=memory, args=call_args,
                 max_steps=args.max_steps, engine=args.engine)
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if args.json:
        print(json.dumps(state_json(result), indent=2))
    else:
        sys.stdout.write(state_text(result))
    return 0




def _list_rules() -> int:
    width = max(len(name) for name in RULES)
    for rule in RULES.values():
        print(f"{rule.name:<{width}}  {rule.summary}\n{'':<{width}}  source: "
              f"docs/timing-rules.md#{rule.name}; {rule.source}")
    return 0


def _report(args: argparse.Namespace) -> int:
    if args.list_rules:
        return _list_rules()
    if not args.file:
        raise PentsimError("pentsim report needs a FILE (or --list-rules)")
    program = _assembled(args.file)
    regs, memory, call_args = parse_inputs(args)
    memory = memory_fitting(program, memory)
    options = Options(cpu=args.cpu, disabled=frozenset(args.no), memo=not args.no_memo)
    report = timed_report(program, args.entry, args.model, options, args.warm, regs, memory,
                          call_args, args.max_steps, steps=bool(args.html))
    for warning in report.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if args.html:
        size = len(report.save(args.html).read_bytes())
        print(f"wrote {args.html} ({size / 1024:.0f} KB): open it in a browser")
        return 0
    if args.json:
        print(json.dumps(report.json(), indent=2))
        return 0
    print(report.text(args.timeline_limit if args.timeline else None))
    return 0


def _check(args: argparse.Namespace) -> int:
    """Check every file given: one line per difference or 'ok'; a listing without an
    expectation file is named and skipped. Exit 2 if any file had an error, else 1 if any
    expectation differed."""
    errors = failed = 0
    for path in args.files:
        try:
            diffs = check(path)
        except NoExpectations as e:
            print(e.message)
            continue
        except PentsimError as e:
            print(e.render(), file=sys.stderr)
            errors += 1
            continue
        for line in diffs:
            print(line)
        failed += bool(diffs)
        if not diffs:
            print(f"{expectation_path(path)}: ok")
    return EXIT_USER_ERROR if errors else 1 if failed else 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pentsim",
        description="A cycle-approximate Pentium MMX (P55C) simulator for MASM listings.",
        epilog="Run 'pentsim COMMAND --help' for the options of one command.",
    )
    parser.add_argument("--version", action="version", version=f"pentsim {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = commands.add_parser(
        "parse", help="assemble a listing and print addresses, encodings and sizes",
        description="Parse and lay out MASM listings (following INCLUDEs) and print each "
                    "instruction and data item with its address, bytes and size beside the "
                    "source line it came from.")
    p.add_argument("files", nargs="+", metavar="FILE", help="MASM listing(s) to assemble")
    shown = p.add_mutually_exclusive_group()
    shown.add_argument("--json", action="store_true", help="print the program as JSON")
    shown.add_argument("--source", action="store_true",
                       help="print normalised MASM source that assembles to the same bytes")
    p.set_defaults(handler=_parse)

    r = commands.add_parser(
        "run", help="run a listing and print the final registers and memory",
        description="Run one procedure of a listing from a fresh machine (GPRs 0, ESP at "
                    "the top of a 64 KiB stack, FPU after FNINIT) until it returns, then "
                    "print every register (changed ones marked) and every data symbol.")
    r.add_argument("file", metavar="FILE", help="MASM listing to run")
    add_input_arguments(r)
    r.add_argument("--json", action="store_true", help="print the final state as JSON")
    r.add_argument("--engine", choices=ENGINES, default="scalar",
                   help="scalar (default) or batched: the call as the one lane of a batch "
                        "(the engine `pentsim render` draws with); the same result")
    r.set_defaults(handler=_run)

    c = commands.add_parser(
        "report", help="run a listing and report its P55C cycles: pairing, CPI, stalls, why",
        description="Run one procedure with a Trace and time it on a model of the Pentium MMX "
                    "(or the P54C): a summary (instructions, clocks, CPI, IPC, pairing %, "
                    "stalls by reason) for the whole run and for each '; PMMX-BEGIN name' "
                    "region, a per-instruction table with the reason for every stall and "
                    "every failure to pair, and optionally the U/V timeline. By default the "
                    "call is a first call: cold caches, empty BTB.")
    c.add_argument("file", metavar="FILE", nargs="?", help="MASM listing to run and time")
    add_input_arguments(c)
    c.add_argument("--json", action="store_true", help="print the pentsim.report/1 JSON")
    c.add_argument("--warm", action="store_true",
                   help="call the entry once first and report the second call")
    add_cpu_argument(c)
    c.add_argument("--model", choices=sorted(MODELS), default="full",
                   help="full (every rule, default), pairing (pairing only, no stalls) or "
                        "count (one clock per instruction)")
    c.add_argument("--no", action="append", default=[], metavar="RULE",
                   help="switch a rule off (ablation); repeatable; see --list-rules")
    c.add_argument("--no-memo", action="store_true", help="time every step of the full "
                   "model, without replaying blocks (the same report, slower: to compare)")
    c.add_argument("--html", metavar="OUT.html", help="write the interactive page instead: "
                   "source, table, U/V timeline with stall reasons, step mode")
    c.add_argument("--timeline", action="store_true", help="also print the U/V timeline")
    c.add_argument("--timeline-limit", type=at_least(1, 200), default=200, metavar="N",
                   help="issue slots the timeline shows (default 200)")
    c.add_argument("--list-rules", action="store_true",
                   help="list the timing rules with their sources and exit")
    c.set_defaults(handler=_report)

    k = commands.add_parser(
        "check", help="compare cycle reports with NAME.expect.toml regression expectations",
        description="For each listing (or its NAME.expect.toml), run it as each [[runs]] table "
                    "says and compare each region's instructions, clocks, paired, "
                    "pairing_pct, cpi or executions with the expected values. Prints one "
                    "line per difference; a listing without expectations is named and "
                    "skipped. Exits 1 if any value differs, 2 if a file has an error.")
    k.add_argument("files", nargs="+", metavar="FILE", help="x.asm or x.expect.toml")
    k.set_defaults(handler=_check)

    render_command.add_parser(commands)
    scene_command.add_parser(commands)
    schedule_command.add_parser(commands)
    diff_command.add_parser(commands)
    latency_command.add_parser(commands)
    chart_commands.add_parser(commands, add_methods_parser, add_scene_chart_parser)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(negative_values_attached(
        sys.argv[1:] if argv is None else argv))
    try:
        return args.handler(args)
    except PentsimError as e:
        print(e.render(), file=sys.stderr)
        return EXIT_USER_ERROR
    except BrokenPipeError:  # `pentsim parse … | head`
        return 0
    except OSError as e:  # a file name the system refuses (too long, …): the user's to fix
        print(f"error: {shown_name(e.filename or '')}: {e.strerror or e}", file=sys.stderr)
        return EXIT_USER_ERROR


if __name__ == "__main__":
    sys.exit(main())
