"""Write docs/accuracy.md and docs/p54c_comparison.txt: how well the model matches evidence
that nobody here wrote.

Two kinds of evidence: the published worked examples with the clocks their authors state
(tests/timing/test_worked_examples.py, listings in tests/data/worked/), and the measured
P54C instruction table (docs/data/, compared with `pentsim latency --compare`). The page is
generated so that it never drifts from the model; run it after changing a rule:

    python3 -m tools.accuracy          # under a minute
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from pathlib import Path

from pentsim.latency import instlat
from pentsim.timing import Options
from tests.timing.test_worked_examples import EXAMPLES, OUT_OF_SCOPE, model_clocks, model_starts

ROOT = Path(__file__).resolve().parents[1]
MEASURED = ROOT / "docs/data/GenuineIntel000052C_P54C_InstLatX86.txt"

CATEGORIES = {
    "integer ALU": {"add", "adc", "sub", "sbb", "and", "or", "xor", "cmp", "test", "neg", "not",
                    "inc", "dec", "bt", "bts", "btr", "btc", "bsf", "bsr", "xadd", "cmpxchg",
                    "cmpxchg8b", "aaa", "aas", "daa", "das", "clc", "stc", "cmc", "cld", "std",
                    "lahf", "sahf"} | {f"set{c}" for c in ("b", "e", "ne", "a")},
    "shifts and rotates": {"shl", "shr", "sar", "rol", "ror", "rcl", "rcr", "shld", "shrd"},
    "multiply and divide": {"mul", "imul", "div", "idiv", "aam", "aad"},
    "moves and extensions": {"mov", "movzx", "movsx", "xchg", "lea", "cbw", "cwde", "cwd",
                             "cdq", "bswap", "push", "pop", "xlat", "pusha", "popa", "pushad",
                             "popad", "pushf", "popf", "pushfd", "popfd"},
}
# What is known about the lines the model does not match, by the first word of their name.
KNOWN = {
    "ADD": "a 16/32-bit immediate costing more than the pair.imm32 rule gives: ADD r32,imm32 "
           "measures 2.33 with the encoding ADD r32,0x4000 measures 1.00 in, and ADD eax,imm32 "
           "runs slower in its T test than in its L test on the same register, so the extra "
           "is the test's code, not a rule (rules page, finding 9)",
    "PUSH": "PUSH imm32 + POP: the long-immediate effect of finding 9",
    "MOV r": "load + store of one location: r8 matches; r16/r32 cost a clock more than the "
             "rules give and their T tests more still, for a reason no source names (both "
             "lines store to memory, whose path on the test machine is slow)",
    "FSIN80 (0.0) + FADD": "the FADD after a zero argument adds 1 clock where its latency "
                           "is 3 (after FCOS(0.739…) it adds 3): no rule gives both (finding "
                           "17)",
    "FCOS80 (0.0) + FADD": "as FSIN(0.0) + FADD (finding 17)",
    "FSIN80 (0.0)": "T 17 against L 16: the independent copies run slower than the chain; the "
                    "model's run at the latency (finding 17)",
    "FSIN80 (1.0)": "1.0 is reduced to 1 - pi/2 = -0.57: 96 clocks for FSIN, the most of its "
                    "group (86-96), where the rule gives 90 (finding 17)",
    "FCOS80 (Pi)": "pi is reduced to nearly 0: 77 clocks for FCOS, the most of its group "
                   "(71-77), where the rule gives 72 (finding 17)",
    "FDIV80": "41 clocks measured at 64-bit precision (39 for x/0.5); A00, GPBB, Norton and "
              "MAME all give 39; the model keeps 39 (finding 8)",
}


def _category(line: instlat.Line) -> str:
    name = line.measured.name
    if "0x66" in name:
        return "prefixes"
    forms = line.bench.unit if line.bench else ()
    mnemonic = forms[0].mnemonic if forms else name.split()[0].lower()
    if mnemonic.startswith("f") or mnemonic.startswith("fdiv") or mnemonic.startswith("fsqrt"):
        return "x87"
    if any(t.size == 2 and t.kind in ("r", "m") for f in forms for t in f.operands):
        return "prefixes"  # 16-bit operands: the 66h prefix
    for category, members in CATEGORIES.items():
        if mnemonic in members:
            return category
    return "other (strings, CPUID, RDTSC)"


def _known(line: instlat.Line) -> str:
    name = line.measured.name
    for key, text in KNOWN.items():
        if name.startswith(key):
            return text
    return ""


def comparison(lines: list[instlat.Line]) -> list[str]:
    by: dict[str, list[instlat.Line]] = defaultdict(list)
    for x in lines:
        if x.result is not None:
            by[_category(x)].append(x)
    out = ["| category | compared | L and T within | share | MAPE L | MAPE T |",
           "|---|---|---|---|---|---|"]
    for category in [*CATEGORIES, "prefixes", "x87", "other (strings, CPUID, RDTSC)"]:
        group = by.get(category, [])
        if not group:
            continue
        s = instlat.summarize(group)
        out.append(f"| {category} | {s.compared} | {s.both_within} | "
                   f"{100 * s.both_within / s.compared:.1f} % | {s.latency_mape:.1f} % | "
                   f"{s.throughput_mape:.1f} % |")
    s = instlat.summarize(lines)
    out.append(f"| **all** | **{s.compared}** | **{s.both_within}** | "
               f"**{100 * s.both_within / s.compared:.1f} %** | {s.latency_mape:.1f} % | "
               f"{s.throughput_mape:.1f} % |")
    wrong = [x for x in lines if x.result is not None and not instlat.line_ok(x)]
    wrong.sort(key=lambda x: -_error(x))
    out += ["", f"Every line the model does not match ({len(wrong)}), largest error first:", "",
            "| # | measured form | measured L / T | model L / T | what is known |",
            "|---|---|---|---|---|"]
    for x in wrong:
        m, r = x.measured, x.result
        out.append(f"| {m.index} | `{m.name}` | {_pair(m.latency, m.throughput)} | "
                   f"{_pair(r.latency, r.throughput)} | {_known(x)} |")
    skipped = [x for x in lines if x.result is None]
    reasons: dict[str, list[int]] = defaultdict(list)
    for x in skipped:
        reasons[x.reason].append(x.measured.index)
    out += ["", f"Lines not compared ({len(skipped)}), by reason:", ""]
    out += [f"- {reason}: lines {', '.join(map(str, idx))}" for reason, idx in
            sorted(reasons.items(), key=lambda kv: kv[1][0])]
    return out


def _error(x: instlat.Line) -> float:
    errs = [abs(a - b) / b for a, b in ((x.result.latency, x.measured.latency),
                                         (x.result.throughput, x.measured.throughput))
            if a is not None and b]
    return max(errs, default=0.0)


def _pair(a: float | None, b: float | None) -> str:
    return " / ".join("-" if v is None else f"{v:g}" for v in (a, b))


def examples() -> list[str]:
    out = ["| example | source | CPU | stated | model | verdict |", "|---|---|---|---|---|---|"]
    matched = total = 0
    for e in EXAMPLES:
        for cpu in e.cpus:
            parts, ok = [], True
            if e.clocks is not None:
                got = model_clocks(e, cpu)
                unit = " per iteration" if e.trips else ""
                parts.append((f"{e.clocks:g} clocks{unit}", f"{got:g}"))
                ok &= got == e.clocks
            if e.starts is not None:
                got_starts = model_starts(e, cpu)
                stated = [s for s in e.starts if s is not None]
                model = [g for g, s in zip(got_starts, e.starts) if s is not None]
                parts.append(("issue clocks " + ",".join(map(str, stated)),
                              ",".join(map(str, model))))
                ok &= model == stated
            total += 1
            matched += ok
            out.append(f"| {e.key} | {e.source} | {cpu.upper()} | "
                       f"{'; '.join(p[0] for p in parts)} | {'; '.join(p[1] for p in parts)} | "
                       f"{'match' if ok else '**differs**'} |")
    out += ["", f"{matched} of {total} stated numbers match.", "", "Out of scope:", ""]
    out += [f"- **{k}**: {v}" for k, v in OUT_OF_SCOPE.items()]
    return out


TRUST = """## How far to trust a report

- **Pairing, AGI, decode and latency rules** are what every worked example and most of the
  measured table check: where a report says two instructions pair, or that one waits a
  clock for an address or a result, that follows a published rule (docs/timing-rules.md
  names it) and, for the examples above, matches the authors' clock counts exactly.
- **Single instructions** match the measured P54C table within 0.1 clock (or 5 % above 2
  clocks) for the share given above; the lines that do not match are listed with what is
  known about each. The P55C has no such table: its instruction clocks are Agner Fog's.
- **Memory beyond L1** is one number per miss (`miss_clocks`, `write_clocks` from the CPU
  description's nanoseconds). A report of a cold run tells you how many misses there are
  and roughly what they cost; a real board's L2, DRAM pages and bus can differ by a factor
  of two (Agner's own 3-miss loop is "60 or so" clocks).
- **Branch prediction** follows Agner's reverse-engineered BTBs. A branch whose pattern the
  real predictor learns differently will cost 4-5 clocks per difference; loops and simple
  patterns are predicted as Agner describes.
- **Not modelled**: the L2 and DRAM timing beyond one miss cost, self-modifying code,
  segment loads, interrupts, the P54C BTB's tagging by the preceding pair, close-jump BTB
  aliasing, and data-dependent instruction times other than those the rules page lists
  (zero divides and square roots, FSIN/FCOS arguments, bit scans, CPUID leaves, PUSHA/POPA
  alignment, REP counts). The FSIN/FCOS rule is read off one chip's measurements; treat its
  clocks as good to about 5 %.
"""


def _trig_note(lines: list[instlat.Line]) -> str:
    """How the FSIN/FCOS lines fare: their clocks follow a rule fitted to them (finding 17),
    so the share without them is given too."""
    trig = [x for x in lines if x.result is not None and x.measured.name.startswith(("FSIN",
                                                                                     "FCOS"))]
    if not trig:
        return ""
    rest = instlat.summarize([x for x in lines if x not in trig])
    ok = sum(instlat.line_ok(x) for x in trig)
    return (f"Of the {len(trig)} FSIN/FCOS lines, whose argument rule was read off these "
            f"lines (finding 17 of the rules page: no source gives one), {ok} match; the other "
            f"{rest.compared} lines match in {rest.both_within} cases "
            f"({100 * rest.both_within / rest.compared:.1f} %). ")


def page(lines: list[instlat.Line]) -> str:
    s = instlat.summarize(lines)
    head = [
        "# How accurate is pentsim?",
        "",
        "Generated by `python3 -m tools.accuracy` (do not edit): the model against evidence "
        "that nobody here wrote. The rules and their sources are in "
        "[timing-rules.md](timing-rules.md); where the evidence and a rule disagreed, the "
        "finding is written there.",
        "",
        "## Published worked examples",
        "",
        "Each example is a test (tests/timing/test_worked_examples.py): the sequence as a "
        "region timed `--warm` between two CLDs, with the data and registers it assumes; "
        "loops are measured per iteration by differencing two trip counts. Examples flagged "
        "P5 run on the P54C model, P5/PMMX ones on both.",
        "",
        *examples(),
        "",
        "## The measured P54C table",
        "",
        f"`pentsim latency --compare docs/data/{MEASURED.name} --cpu p54c` times every line "
        "of the InstLatX86 measurements of a 167 MHz P54C the way the tool measured it (a "
        "dependent chain for L, independent copies for T, two unroll counts differenced) and "
        f"compares. {s.compared} lines are compared; {s.both_within} "
        f"({100 * s.both_within / s.compared:.1f} %) match in both L and T within 0.1 clock "
        "(or 5 % above 2 clocks). "
        f"{_trig_note(lines)}The full line-by-line output is "
        "[p54c_comparison.txt](p54c_comparison.txt).",
        "",
        *comparison(lines),
        "",
        TRUST,
    ]
    return "\n".join(head)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=str(ROOT / "docs"), help="directory (default docs/)")
    args = parser.parse_args()
    lines = instlat.compare(instlat.read(MEASURED), Options(cpu="p54c"))
    out = Path(args.out)
    (out / "p54c_comparison.txt").write_text(
        "Generated by python3 -m tools.accuracy: pentsim latency --compare "
        f"docs/data/{MEASURED.name} --cpu p54c\n\n" + instlat.report(lines, "p54c") + "\n")
    (out / "accuracy.md").write_text(page(lines))
    s = instlat.summarize(lines)
    print(f"wrote {out / 'accuracy.md'} and {out / 'p54c_comparison.txt'}: {s.both_within} of "
          f"{s.compared} P54C lines within tolerance")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
