"""How much of a basic block can pair, over every order its dependences allow.

The article's Table 1 says Z-buffer section #2 pairs 92.86 % of its instructions. Whether
any order of section #2 can do that is a question about the block alone: its dependences
(which instruction must stay before which) and the P5's pairing rules (which two
consecutive instructions may issue together). This tool answers it exactly:

1. The region's instructions (one execution of a `; PMMX-BEGIN` region, listing order) and
   their dependences: a register or flag read after a write (RAW), a write after a read
   (WAR) or a write (WAW), and two memory accesses of which one writes, unless they are
   provably disjoint (two named variables whose bytes do not overlap, or the same base
   register, unchanged in between, at displacements that do not overlap; a stack access
   conflicts with every other memory access). With --rename the register WAR and WAW
   edges are dropped, as if a free register could take every value (the most renaming
   could buy); RAW edges and memory always stay.
2. Whether I1 (in U) and I2 (right after it, in V) pair: pentsim's own `pairing` model
   (the full model's pairing rules, pentsim.timing.simple.PairingModel) run on the two
   instructions alone. So the rules are the model's, not restated here.
3. The largest number of pairs over all legal orders: a search over the sets of
   instructions already placed (each a down-set of the dependence graph), where the next
   slot is one ready instruction alone or two that pair. Every order the hardware could
   run is among those searched, so no order pairs more: the bound is exact for the
   pairing rules (stalls, which the pairing model leaves out, cannot add pairs).
4. One order that reaches the bound, checked by running the pairing model on it.

Besides the search, the counting argument that bounds MMX code: an MMX instruction that
touches memory (or a GPR) issues only in U and pairs only with a register-only MMX
instruction after it, so M such instructions need M slots of their own, and at most
min(M, R) of the R register-only MMX instructions can share them.

    python -m tools.pairing_bound asm/article/zbuf_part2.asm --region zbuf_section2 [--no RULE]

(--no switches a timing rule off, as `pentsim report --no` does: `--no mmx.external` asks
what would pair if MMX memory forms paired like any other instruction.)
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path

from pentsim.exec.machine import Trace
from pentsim.masm import assemble
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Instr, Mem, Program
from pentsim.timing import RULES, Options, make_model
from pentsim.timing.static import StaticInfo, static_info

STACK_REG = "esp"


@dataclass(frozen=True)
class Block:
    """The region's instructions in listing order, their dependences and pairable pairs."""

    instrs: tuple[Instr, ...]
    preds: tuple[frozenset[int], ...]  # positions that must come first
    pairs: frozenset[tuple[int, int]]  # (u, v): v right after u in V pairs with it
    rename: bool

    @property
    def n(self) -> int:
        return len(self.instrs)


def region_instructions(program: Program, region: str) -> tuple[Instr, ...]:
    """The static instructions of `region`, in listing order."""
    found = tuple(i for i in program.instructions if region in i.regions)
    if not found:
        names = sorted({r for i in program.instructions for r in i.regions})
        raise PentsimError(f"no region {region!r}", "regions: " + ", ".join(names)
                           if names else "the listing has no PMMX-BEGIN regions")
    return found


def _mem(instr: Instr) -> Mem | None:
    return next((o for o in instr.operands if isinstance(o, Mem)), None)


def _writes_memory(instr: Instr, info: StaticInfo) -> bool:
    """A store, a read-modify-write or a PUSH: its memory operand is its destination."""
    if info.kind in ("push", "call"):
        return True
    return bool(instr.operands) and isinstance(instr.operands[0], Mem) and \
        instr.mnemonic not in ("cmp", "test")


def _touches_memory(instr: Instr, info: StaticInfo) -> bool:
    return _mem(instr) is not None or info.stack_op


def _disjoint(a: Instr, b: Instr, infos: Mapping[int, StaticInfo], between: Sequence[int]
              ) -> bool:
    """Provably different bytes: two fixed addresses that do not overlap, or one base
    register that nothing between them writes, at non-overlapping displacements."""
    if infos[a.index].stack_op or infos[b.index].stack_op:
        return False
    ma, mb = _mem(a), _mem(b)
    if ma is None or mb is None or ma.index is not None or mb.index is not None:
        return False
    if ma.base != mb.base:
        return False
    if ma.base is not None and any(ma.base.name in infos[k].writes for k in between):
        return False
    return ma.disp + ma.size <= mb.disp or mb.disp + mb.size <= ma.disp


def dependences(instrs: Sequence[Instr], infos: Mapping[int, StaticInfo], rename: bool
                ) -> tuple[frozenset[int], ...]:
    """For each position, the earlier positions it must stay after."""
    preds = []
    for j, b in enumerate(instrs):
        sj, before = infos[b.index], set()
        for i in range(j):
            a = instrs[i]
            si = infos[a.index]
            raw = bool(si.writes & sj.reads) or bool(si.flags_written & sj.flags_read)
            false_regs = (si.reads & sj.writes) | (si.writes & sj.writes)
            if rename:  # renaming frees registers, never ESP (PUSH/POP use it) or flags
                false_regs &= {STACK_REG}
            false = bool(false_regs) or bool(si.flags_read & sj.flags_written) or \
                bool(si.flags_written & sj.flags_written)
            memory = (_touches_memory(a, si) and _touches_memory(b, sj) and
                      (_writes_memory(a, si) or _writes_memory(b, sj)) and
                      not _disjoint(a, b, infos, [instrs[k].index for k in range(i + 1, j)]))
            if raw or false or memory:
                before.add(i)
        preds.append(frozenset(before))
    return tuple(preds)


class PairOracle:
    """Whether two instructions pair, asked of pentsim's pairing model on the two alone.

    With `rename`, a pair the model refuses only for a write-after-write of a register
    (which a rename removes: the second write goes to another register) counts as one,
    provided V reads nothing U writes (a true dependence, which no rename removes)."""

    def __init__(self, instrs: Sequence[Instr], options: Options, rename: bool = False):
        self.program = Program("<block>", [replace(i, index=k) for k, i in enumerate(instrs)],
                               [], {}, {}, [])
        self.options = options
        self.rename = rename
        self.infos = [static_info(i, options) for i in self.program.instructions]

    def pairs(self, u: int, v: int) -> bool:
        trace = Trace(self.program, [(u, (), v), (v, (), -1)])
        first, second = make_model("pairing", self.program, self.options).run(trace).issues
        if second.pipe == "V":
            return True
        su, sv = self.infos[u], self.infos[v]
        true_dependence = bool(su.writes & sv.reads) or bool(su.flags_written & sv.flags_read)
        return self.rename and (first.unpaired or "").startswith("WAW") and \
            not true_dependence and not (su.writes & sv.writes & {STACK_REG})

    def paired(self, order: Sequence[int]) -> int:
        """Instructions that issue as half of a pair when the block runs in `order`."""
        steps = [(p, (), q) for p, q in zip(order, [*order[1:], -1])]
        timeline = make_model("pairing", self.program, self.options).run(
            Trace(self.program, steps))
        return sum(1 for issue in timeline.issues if issue.partner is not None)


def block(program: Program, region: str, rename: bool = False,
          options: Options | None = None) -> Block:
    opts = options or Options()
    instrs = region_instructions(program, region)
    infos = {i.index: static_info(i, opts) for i in instrs}
    preds = dependences(instrs, infos, rename)
    oracle = PairOracle(instrs, opts, rename)
    pairs = frozenset((u, v) for u in range(len(instrs)) for v in range(len(instrs))
                      if u != v and oracle.pairs(u, v))
    return Block(instrs, preds, pairs, rename)


@dataclass(frozen=True)
class Bound:
    pairs: int  # the most pairs any legal order makes
    order: tuple[int, ...]  # one order that makes them (positions in listing order)

    def pairing_pct(self, n: int) -> float:
        return 100.0 * 2 * self.pairs / n if n else 0.0


def best_pairing(b: Block) -> Bound:
    """The largest number of pairs over every order that keeps the dependences."""
    full = (1 << b.n) - 1
    preds = [sum(1 << p for p in ps) for ps in b.preds]
    partners = {u: [v for (x, v) in b.pairs if x == u] for u in range(b.n)}

    @cache
    def best(done: int) -> tuple[int, tuple[int, ...]]:
        if done == full:
            return 0, ()
        ready = [k for k in range(b.n) if not done >> k & 1 and preds[k] & ~done == 0]
        result = (-1, ())
        for u in ready:
            after = done | 1 << u
            n, rest = best(after)
            if n > result[0]:
                result = (n, (u, *rest))
            for v in partners[u]:
                if not after >> v & 1 and preds[v] & ~after == 0:
                    n, rest = best(after | 1 << v)
                    if n + 1 > result[0]:
                        result = (n + 1, (u, v, *rest))
        return result

    pairs, order = best(0)
    return Bound(pairs, order)


def counting_bound(b: Block, options: Options | None = None) -> tuple[int, int, int]:
    """(M, R, most paired instructions): M MMX instructions that touch memory or a GPR (one
    U slot each, partnered only by a register-only MMX instruction), R register-only MMX
    instructions, and what the rules allow at most if every other instruction paired."""
    opts = options or Options()
    infos = [static_info(i, opts) for i in b.instrs]
    mmx = [s for s in infos if s.family == "mmx"]
    m = sum(1 for s in mmx if s.tc.mmx_external)
    r = len(mmx) - m
    others = b.n - len(mmx)
    # M slots each pair with at most one register-only MMX; the rest (R - that) and the
    # others can pair among themselves
    shared = min(m, r)
    rest = r - shared + others
    return m, r, 2 * shared + 2 * (rest // 2)


def report(path: Path, region: str, options: Options | None = None) -> str:
    program = assemble(path)
    off = sorted((options or Options()).disabled)
    lines = [f"{path}: region {region}, pairing rules of pentsim's P55C model"
             + (f" without {', '.join(off)}" if off else "")]
    for rename in (False, True):
        b = block(program, region, rename, options)
        bound = best_pairing(b)
        check = PairOracle(b.instrs, options or Options()).paired(bound.order)
        checked = (f"the pairing model pairs {check} instructions in it" if not rename else
                   f"the pairing model, on the listing's names, pairs {check}")
        what = ("registers renamed at will (their WAR/WAW dropped; the order below keeps "
                "the listing's names, so a value\n  that a later write would clobber sits "
                "in another register)") if rename else "as written"
        lines += ["", f"{what}: {b.n} instructions, {sum(len(p) for p in b.preds)} "
                  f"dependences, {len(b.pairs)} pairable ordered pairs",
                  f"  most pairs over every legal order: {bound.pairs} ({2 * bound.pairs} of "
                  f"{b.n} instructions paired = {bound.pairing_pct(b.n):.2f} %, "
                  f"{b.n - bound.pairs} issue slots)",
                  f"  an order that reaches it ({checked}):"]
        lines += [f"    {b.instrs[p].loc.line:>4}  {b.instrs[p].text}" for p in bound.order]
    m, r, most = counting_bound(b, options)
    if "mmx.external" in off:
        return "\n".join(lines) + "\n"
    lines += ["", f"counting bound: {m} MMX instructions touch memory or a GPR (U only, one "
              f"slot each), {r} are register-only: at most {most} of {b.n} can pair "
              f"({100.0 * most / b.n:.2f} %) even with no dependences at all"]
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tools.pairing_bound",
        description="The most instructions of one region that can pair, over every order "
                    "its dependences allow (exact search), with an order that reaches it.")
    parser.add_argument("file", type=Path, help="a listing (e.g. asm/article/zbuf_part2.asm)")
    parser.add_argument("--region", required=True, help="the PMMX-BEGIN region")
    parser.add_argument("--no", action="append", default=[], metavar="RULE",
                        help="switch a timing rule off (pentsim report --list-rules)")
    args = parser.parse_args(argv)
    try:
        unknown = [r for r in args.no if r not in RULES]
        if unknown:
            raise PentsimError(f"unknown rule {', '.join(unknown)}",
                               "pentsim report --list-rules lists them")
        options = Options(disabled=frozenset(args.no))
        sys.stdout.write(report(args.file, args.region, options))
    except PentsimError as e:
        print(e.render(), file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
