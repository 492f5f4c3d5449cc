"""Every MMX instruction form, run on the host CPU and by pentsim, compared case by case.

Why: the CI test (test_mmx_oracle.py) and the long sweep (tools/sweep_mmx.py) must run the
same comparison, so the forms, the inputs and the comparison live here and both import them.
The expected values come only from the host CPU (tests/oracle/jit.py); pentsim's
`mmx_ops` is what is being checked.

Each case is one 24-byte record: `a` at +0, `b` at +8 and the result at +16. A form's
prologue loads mm0 = a and, for register sources, mm1 = b; a memory source or destination is
the qword `b` itself, at [rdi+8]. Forms that write memory are judged by the whole qword at
[rdi+8] afterwards, so a MOVD to m32 that touched more than 4 bytes would show up.

No worker subprocess is used: MMX instructions raise no exceptions and every memory operand
lies inside its record, so nothing here can kill the process.
"""

from __future__ import annotations

import functools
import zlib
from dataclasses import dataclass, field

import numpy as np

from pentsim.isa.mmx_ops import M32, M64, MMX_OPS, MMX_SHIFTS, MmxOp, movd, movq
from tests.oracle.jit import HostFunction

RECORD = 24
_LOAD_A = "movq mm0, qword ptr [rdi]"
_LOAD_B = "movq mm1, qword ptr [rdi+8]"
_STORE_MM0 = "movq qword ptr [rdi+16], mm0"
_STORE_B = "mov rax, qword ptr [rdi+8]; mov qword ptr [rdi+16], rax"
_MEM32 = "dword ptr [rdi+8]"
_MEM64 = "qword ptr [rdi+8]"

SHIFT_IMMEDIATES = (0, 1, 7, 8, 15, 16, 17, 31, 32, 33, 63, 64, 65, 127, 128, 255)


@dataclass(frozen=True)
class MmxForm:
    """One operand form of one instruction: how the host runs it, how pentsim computes it."""

    text: str  # the instruction under test, exactly as assembled
    mnemonic: str
    operands: str  # e.g. "mm, mm", "mm, m64", "mm, imm8", "r32, mm"
    prologue: str
    epilogue: str
    model: MmxOp = field(compare=False)  # pentsim's result for the record's (a, b)
    counts: bool = False  # b is a shift count: draw it from shift_counts()
    imm: int | None = None


def _two_operand_forms(mnemonic: str) -> list[MmxForm]:
    op = MMX_OPS[mnemonic]
    counts = mnemonic in MMX_SHIFTS
    forms = [
        MmxForm(f"{mnemonic} mm0, mm1", mnemonic, "mm, mm", f"{_LOAD_A}; {_LOAD_B}",
                _STORE_MM0, op, counts),
        # keystone wants "qword ptr" even where the CPU reads only m32 (punpckl*).
        MmxForm(f"{mnemonic} mm0, {_MEM64}", mnemonic, "mm, m64", _LOAD_A, _STORE_MM0, op, counts),
    ]
    if counts:
        forms += [MmxForm(f"{mnemonic} mm0, {imm}", mnemonic, "mm, imm8", _LOAD_A, _STORE_MM0,
                          _with_count(op, imm), imm=imm)
                  for imm in SHIFT_IMMEDIATES]
    return forms


def _with_count(op: MmxOp, imm: int) -> MmxOp:
    return lambda a, _b: op(a, imm)


def _move_forms() -> list[MmxForm]:
    def load_a_and_rax(text: str, operands: str, model: MmxOp,
                       epilogue: str = _STORE_MM0) -> MmxForm:
        # rax starts as all of b, so a MOVD mm0, eax that used more than eax would show.
        return MmxForm(text, text.split()[0], operands,
                       f"{_LOAD_A}; mov rax, qword ptr [rdi+8]", epilogue, model)

    return [
        load_a_and_rax("movd mm0, eax", "mm, r32", movd),
        # Writing eax zero-extends into rax in long mode; on the P55C eax is the register.
        load_a_and_rax("movd eax, mm0", "r32, mm", lambda a, b: movd(b, a),
                       "mov qword ptr [rdi+16], rax"),
        MmxForm(f"movd mm0, {_MEM32}", "movd", "mm, m32", _LOAD_A, _STORE_MM0, movd),
        MmxForm(f"movd {_MEM32}, mm0", "movd", "m32, mm", _LOAD_A, _STORE_B,
                lambda a, b: (b & ~M32) | movd(b, a)),  # only the low 4 bytes of b change
        MmxForm("movq mm0, mm1", "movq", "mm, mm", f"{_LOAD_A}; {_LOAD_B}", _STORE_MM0, movq),
        MmxForm(f"movq mm0, {_MEM64}", "movq", "mm, m64", _LOAD_A, _STORE_MM0, movq),
        MmxForm(f"movq {_MEM64}, mm0", "movq", "m64, mm", _LOAD_A, _STORE_B,
                lambda a, b: movq(b, a)),
    ]


FORMS: tuple[MmxForm, ...] = tuple(
    form for mnemonic in sorted(MMX_OPS) for form in _two_operand_forms(mnemonic)
) + tuple(_move_forms())


# --- inputs -------------------------------------------------------------------------------

# Per lane width, the values where saturation, sign and carry rules change, including the
# limits of the next narrower width (where packs saturate).
_EDGES = {
    8: (0, 1, 2, 0x7E, 0x7F, 0x80, 0x81, 0xFE, 0xFF),
    16: (0, 1, 2, 0x7F, 0x80, 0xFF, 0x100, 0x4000, 0x7FFE, 0x7FFF, 0x8000, 0x8001,
         0xC000, 0xFF7F, 0xFF80, 0xFF81, 0xFFFE, 0xFFFF),
    32: (0, 1, 2, 0x7FFF, 0x8000, 0x8001, 0xFFFF, 0x10000, 0x7FFFFFFE, 0x7FFFFFFF,
         0x80000000, 0x80000001, 0xFFFF7FFF, 0xFFFF8000, 0xFFFF8001, 0xFFFFFFFE, 0xFFFFFFFF),
    64: (0, 1, M32, 1 << 32, M64 >> 1, 1 << 63, M64),
}
_SPECIAL_COUNTS = (64, 65, 127, 128, 255, 256, 257, 1 << 16, (1 << 16) + 5, 1 << 32,
                   (1 << 32) + 3, (1 << 32) + 15, 1 << 63, (1 << 63) + 1, M64 - 1, M64)


def _uniform(rng: np.random.Generator, shape: int | tuple[int, ...]) -> np.ndarray:
    return rng.integers(0, 1 << 64, size=shape, dtype=np.uint64, endpoint=False)


def _edge_values(rng: np.random.Generator, n: int) -> np.ndarray:
    """n values made lane by lane from _EDGES (one lane width per value), with about one
    lane in five uniformly random instead."""
    out = np.empty(n, dtype=np.uint64)
    widths = rng.choice(list(_EDGES), size=n)
    for width, edges in _EDGES.items():
        rows = np.flatnonzero(widths == width)
        lanes = 64 // width
        values = np.array(edges, dtype=np.uint64)[rng.integers(len(edges), size=(len(rows), lanes))]
        noise = _uniform(rng, values.shape) & np.uint64(M64 >> (64 - width))
        values = np.where(rng.random(values.shape) < 0.2, noise, values)
        shifts = np.arange(lanes, dtype=np.uint64) * np.uint64(width)
        out[rows] = np.bitwise_or.reduce(values << shifts, axis=1)
    return out


_PAIR_COUNTS = (0, 1, 7, 8, 15, 16, 17, 31, 32, 33, 63, 64, (1 << 32) + 3, 1 << 63, M64)


@functools.cache
def _edge_pairs(counts: bool) -> tuple[np.ndarray, np.ndarray]:
    """Every pair of edge values of one width, each copied into all lanes (or, for shifts,
    every replicated edge with a few counts), so that rare pairs such as 0x8000 * 0x8000 in
    every word are always tried."""
    pairs = set()
    for width, edges in _EDGES.items():
        replicated = [edge * (M64 // ((1 << width) - 1)) for edge in edges]
        right = _PAIR_COUNTS if counts else replicated
        pairs.update((a, b) for a in replicated for b in right)
    a, b = np.array(sorted(pairs), dtype=np.uint64).T
    return a, b


def shift_counts(rng: np.random.Generator, n: int) -> np.ndarray:
    """n 64-bit shift counts: about 45% in 0..70, 15% large specials whose low bits look
    small (2**32 + 3, 2**63 + 1, ...), 40% uniformly random (almost all huge)."""
    small = rng.integers(0, 71, size=n).astype(np.uint64)
    special = np.array(_SPECIAL_COUNTS, dtype=np.uint64)[rng.integers(len(_SPECIAL_COUNTS), size=n)]
    pick = rng.random(n)
    return np.where(pick < 0.45, small, np.where(pick < 0.6, special, _uniform(rng, n)))


def inputs(form: MmxForm, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(a, b) for n cases of `form`; the same form and seed always give the same cases.

    40% of the cases are uniformly random; the other 60% are edge values: as many of
    `_edge_pairs` as fit, then lane-wise mixed edges. A shift count b always comes from
    `shift_counts`, which has its own uniform share.
    """
    rng = np.random.default_rng([seed, zlib.crc32(form.text.encode())])
    n_uniform = n * 2 // 5
    pair_a, pair_b = _edge_pairs(form.counts)
    chosen = rng.permutation(len(pair_a))[: n - n_uniform]
    n_mixed = n - n_uniform - len(chosen)
    a = np.concatenate([_uniform(rng, n_uniform), pair_a[chosen], _edge_values(rng, n_mixed)])
    if form.counts:
        b_uniform, b_mixed = shift_counts(rng, n_uniform), shift_counts(rng, n_mixed)
    else:
        b_uniform, b_mixed = _uniform(rng, n_uniform), _edge_values(rng, n_mixed)
    return a, np.concatenate([b_uniform, pair_b[chosen], b_mixed])


# --- running and comparing ----------------------------------------------------------------

@functools.cache
def _host_function(prologue: str, text: str, epilogue: str) -> HostFunction:
    return HostFunction(prologue, text, epilogue, RECORD)


def run_on_host(form: MmxForm, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The host CPU's result of `form` for each (a, b), in one native call."""
    host = _host_function(form.prologue, form.text, form.epilogue)
    records = np.zeros((len(a), RECORD // 8), dtype=np.uint64)
    records[:, 0], records[:, 1] = a, b
    return host(records.view(np.uint8)).view(np.uint64)[:, 2].copy()


@dataclass(frozen=True)
class Comparison:
    """The outcome of one form over a batch: every case where pentsim and the host differ."""

    form: MmxForm
    cases: int
    mismatches: list[tuple[int, int, int, int]]  # (a, b, host, pentsim)

    def report(self, limit: int = 5) -> str:
        lines = [f"{self.form.text}: {len(self.mismatches)} of {self.cases} cases differ"]
        for a, b, host, model in self.mismatches[:limit]:
            lines.append(f"  a={a:#018x} b={b:#018x}  host={host:#018x}  pentsim={model:#018x}")
        return "\n".join(lines)


def compare(form: MmxForm, a: np.ndarray, b: np.ndarray) -> Comparison:
    """Run `form` on the host and through pentsim for every (a, b), keep the differences."""
    host = run_on_host(form, a, b).tolist()
    model = form.model
    a_list, b_list = a.tolist(), b.tolist()
    modelled = [model(x, y) for x, y in zip(a_list, b_list, strict=True)]
    mismatches = [(a_list[i], b_list[i], want, got)
                  for i, (want, got) in enumerate(zip(host, modelled, strict=True)) if want != got]
    return Comparison(form, len(a_list), mismatches)
