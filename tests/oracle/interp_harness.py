"""Run instruction forms through pentsim's interpreter and compare them with the host CPU.

Why: test_mmx_oracle.py, test_int_oracle.py and test_x87_oracle.py check the pure semantic
functions (`mmx_ops`, `alu`, `f80`). They cannot see the path around those functions: the
assembler's operand forms, the compiled closures' operand readers and writers (sizes, AH at
bits 15:8 of EAX, memory operands), lazy EFLAGS, the x87 stack with TOP and tags, the status
word, and MMX aliasing on the x87 register file. Here the same forms go the whole way
(text -> `assemble_text` -> `Machine` -> closures -> state) and are compared with the host
CPU. The host's values come only from the existing harnesses (`mmx_host`, `int_host`,
`x87_host`): their forms, input generators and run functions are imported.

There are four drivers, each picked for what its comparison needs:

- MMX values: a loop in the simulated program over `mmx_host` records (a, b, result),
  thousands of cases per `Machine.call`. After the first case the MMX instruction takes the
  interpreter's fast path (the x87 view is already TOP = 0 with every tag valid).
- MMX aliasing: one call per case. Each case starts from a random x87 state (exponents,
  TOP, empty tags) set in `CpuState`, since pentsim has no FINCSTP or FFREE to build it in
  the program. The whole register file is then compared with FNSAVE on the host. This hook
  is new here: `mmx_host` loads MMX registers with MOVQ only.
- Integer: one call per case (about 4 us), because each case brings its own input EFLAGS
  (pentsim has no POPFD), and AF can only be read from the state (there is no LAHF or
  PUSHFD). Besides every `int_host` form there are memory-operand forms (the host's operand
  is in its red zone, at [rsp-16]), AH/CH/DH forms, and two-instruction chains that make one
  lazy EFLAGS record meet the next (INC after ADD, ADC after ADD, JE after SUB, ...).
- x87: a loop over `x87_host` records, with FNINIT and FLDCW per case, so one call covers
  every control word. `x87_host.run` only takes snippets by their name in its own table, so
  the new forms (st(1),st; m32/m64 sources; popping forms; FCOMP/FCOMPP; FXCH; ...) run
  through `x87_host_function` below. It is the same loop, and it also stores the status
  word after the stores, to catch an unbalanced stack.

EFLAGS are compared on the bits the instruction defines, and the x87 status word on the
bits `x87_host` compares, plus TOP, SF, ES and B. Everything else is compared in full:
all 32 bits of EAX, ECX and EDX, whole memory qwords, and 80-bit registers.
"""

from __future__ import annotations

import functools
import random
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from pentsim.exec import Machine
from pentsim.exec.machine import STACK_SIZE, STACK_TOP
from pentsim.exec.state import TAG_EMPTY, TAG_VALID, tag_of
from pentsim.isa import f80
from pentsim.masm import assemble_text
from tests.isa import transcendental_forms
from tests.oracle import int_host, mmx_host, x87_host
from tests.oracle.jit import HostFunction
from tests.oracle.x87_host import Snippet

M32 = 0xFFFFFFFF
M64 = (1 << 64) - 1
_HEAD = ".586\n.MMX\n.MODEL FLAT\n.CODE\n"


# --- running pentsim ------------------------------------------------------------------------


def machine(body: str) -> Machine:
    """A Machine whose entry `f` runs `body` (statements split by ';' or newlines), then RET."""
    lines = [s.strip() for s in body.replace(";", "\n").splitlines() if s.strip()]
    source = _HEAD + "f PROC\n" + "".join(f"    {s}\n" for s in lines) + "    ret\nf ENDP\nEND f\n"
    return Machine(assemble_text(source, "interp.asm"))


def run_loop(body: str, records: np.ndarray) -> np.ndarray:
    """Run `body` once per record (uint8, shape (n, stride)), ESI at the record, in one call.

    The loop control (ADD ESI, DEC ECX, JNZ) writes EFLAGS, so `body` must not leave results in
    them. It returns the records as the program left them.
    """
    n, stride = records.shape
    m = machine(f"interp_top:; {body}; add esi, {stride}; dec ecx; jnz interp_top")
    base = m.add_buffer("records", records.tobytes())
    m.call(regs={"esi": base, "ecx": n})
    return np.frombuffer(m.read(base, records.size), np.uint8).reshape(n, stride).copy()


# 16 bytes for a memory operand in the per-case drivers, at the far end of the stack region
# from ESP. A call touches the stack (its return address) and the operand in turn, and Memory
# caches one region, so a buffer of its own costs a region search per access (measured: 12 us
# per MMX case instead of 6).
SCRATCH = STACK_TOP - STACK_SIZE


# --- comparing --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Mismatch:
    """One case: its inputs and every compared field that differs, as (pentsim, host)."""

    inputs: dict[str, int]
    fields: dict[str, tuple[int, int]]

    def __str__(self) -> str:
        given = " ".join(f"{k}={v:#x}" for k, v in self.inputs.items())
        diffs = "; ".join(f"{k}: pentsim {p:#x} host {h:#x}" for k, (p, h) in self.fields.items())
        return f"{given} -> {diffs}"


@dataclass(frozen=True)
class Comparison:
    """The outcome of one form over a batch: how many cases differ, and the first few."""

    text: str
    cases: int
    failures: int
    examples: tuple[Mismatch, ...]

    def report(self, limit: int = 5) -> str:
        lines = [f"{self.text}: {self.failures} of {self.cases} cases differ"]
        return "\n".join(lines + [f"  {m}" for m in self.examples[:limit]])


Columns = Mapping[str, np.ndarray]


def compare(text: str, inputs: Columns, pentsim: Columns, host: Columns,
            masks: Columns | None = None, keep: int = 5) -> Comparison:
    """Compare pentsim's and the host's output columns case by case.

    A column in `masks` (an array or a scalar) is compared on those bits only. Columns may
    be numpy integers or object arrays of Python ints (80-bit values).
    """
    masks = masks or {}
    n = len(next(iter(host.values())))
    differs = {}
    for name, want in host.items():
        got = pentsim[name]
        differs[name] = (got != want) if name not in masks else ((got ^ want) & masks[name]) != 0
    bad = np.flatnonzero(np.logical_or.reduce(list(differs.values())))
    examples = []
    for i in bad[:keep]:
        fields = {}
        for name, d in differs.items():
            if d[i]:
                mask = masks.get(name)
                m = -1 if mask is None else int(np.broadcast_to(mask, (n,))[i])
                fields[name] = (int(pentsim[name][i]) & m, int(host[name][i]) & m)
        examples.append(Mismatch({k: int(v[i]) for k, v in inputs.items()}, fields))
    return Comparison(text, n, len(bad), tuple(examples))


# --- MMX: values, through a loop --------------------------------------------------------------


def mmx_text(form: mmx_host.MmxForm) -> str:
    """The form as pentsim's 32-bit code: the memory operand at [esi+8], and PUNPCKL*'s
    source as the m32 that MASM and the SDM name (keystone wants "qword ptr" there)."""
    text = form.text.replace("[rdi+8]", "[esi+8]")
    return text.replace("qword", "dword") if form.mnemonic.startswith("punpckl") else text


_LOAD_A = "movq mm0, qword ptr [esi]"
_STORE_MM0 = "movq qword ptr [esi+16], mm0"
_EAX_IS_B = "mov eax, dword ptr [esi+8]"
_COPY_B = ("mov eax, dword ptr [esi+8]; mov dword ptr [esi+16], eax;"
           "mov eax, dword ptr [esi+12]; mov dword ptr [esi+20], eax")
# In pentsim's 32-bit code, the prologue and epilogue that give each operand form the
# mmx_host record semantics. "r32, mm" stores EAX into the low half of the result, so the
# high half stays 0, as it does on the host, where writing EAX zero-extends RAX.
_MMX_LOOP = {
    "mm, mm": (f"{_LOAD_A}; movq mm1, qword ptr [esi+8]", _STORE_MM0),
    "mm, m64": (_LOAD_A, _STORE_MM0),
    "mm, m32": (_LOAD_A, _STORE_MM0),
    "mm, imm8": (_LOAD_A, _STORE_MM0),
    "mm, r32": (f"{_LOAD_A}; {_EAX_IS_B}", _STORE_MM0),
    "r32, mm": (f"{_LOAD_A}; {_EAX_IS_B}", "mov dword ptr [esi+16], eax"),
    "m32, mm": (_LOAD_A, _COPY_B),
    "m64, mm": (_LOAD_A, _COPY_B),
}


def mmx_values(form: mmx_host.MmxForm, a: np.ndarray, b: np.ndarray) -> Comparison:
    """`form` for every (a, b): pentsim's loop against `mmx_host.run_on_host`."""
    host = mmx_host.run_on_host(form, a, b)
    records = np.zeros((len(a), mmx_host.RECORD // 8), np.uint64)
    records[:, 0], records[:, 1] = a, b
    prologue, epilogue = _MMX_LOOP[form.operands]
    text = mmx_text(form)
    done = run_loop(f"{prologue}; {text}; {epilogue}", records.view(np.uint8)).view(np.uint64)
    return compare(text, {"a": a, "b": b}, {"result": done[:, 2]}, {"result": host})


# --- MMX: aliasing on the x87 file, one case per call ------------------------------------------

_REG = np.dtype({"names": ["mant", "sexp"], "formats": ["<u8", "<u2"], "offsets": [0, 8],
                 "itemsize": 16})
_SAVED = np.dtype({"names": ["mant", "sexp"], "formats": ["<u8", "<u2"], "offsets": [0, 8],
                   "itemsize": 10})
_FNSAVE = 160  # the 108-byte FNSAVE image (32-bit format): FSW at +4, tags at +8, ST(i) at +28
ALIAS_RECORD = np.dtype({
    "names": ["b", "regs", "free", "top", "rax", "fsw", "ftw", "saved"],
    "formats": ["<u8", (_REG, (8,)), "u1", "u1", "<u8", "<u2", "<u2", (_SAVED, (8,))],
    "offsets": [8, 16, 144, 145, 152, _FNSAVE + 4, _FNSAVE + 8, _FNSAVE + 28],
    "itemsize": 272,
})  # b sits at +8, where the form's memory operand [rdi+8] points; regs[i] is R(i) before


@functools.cache
def mmx_aliasing_host(text: str) -> HostFunction:
    """The host loop for one MMX form, from the x87 state in an ALIAS_RECORD.

    FNINIT, then FLD m80 (a raw copy, which raises nothing) R7 first down to R0, so TOP is 0
    and ST(i) is R(i). Then FFREE every register whose bit is set in `free`, and FINCSTP
    `top` times. RAX is b, as in mmx_host. After the form, RAX is stored and FNSAVE writes
    the FSW, the tag word (by physical register) and ST(0..7).
    """
    loads = [f"fld tbyte ptr [rdi+{16 + 16 * i}]" for i in reversed(range(8))]
    frees = [f"test byte ptr [rdi+144], {1 << i}; jz kept{i}; ffree st({i}); kept{i}:"
             for i in range(8)]
    rotate = ["movzx ecx, byte ptr [rdi+145]", "jrcxz rotated", "rotate: fincstp", "loop rotate",
              "rotated: mov rax, qword ptr [rdi+8]"]
    prologue = "; ".join(["fninit", *loads, *frees, *rotate])
    return HostFunction(prologue, text, f"mov qword ptr [rdi+152], rax; fnsave [rdi+{_FNSAVE}]",
                        ALIAS_RECORD.itemsize)


# Sign/exponents for the registers' x87 state: zero or denormal, near 1, infinity or NaN, the
# same negative, and the pattern an MMX write leaves. Half of them are uniformly random.
_EXPONENTS = np.array([0x0000, 0x3FFF, 0x7FFF, 0x8000, 0xBFFF, 0xFFFF], np.uint16)


def aliasing_records(form: mmx_host.MmxForm, n: int, seed: int) -> np.ndarray:
    """n random starting states: R0's significand is a and R1's is b (mmx_host.inputs),
    every other field random: the exponents, the six other registers, the empty tags, TOP."""
    a, b = mmx_host.inputs(form, n, seed)
    rng = np.random.default_rng([seed, zlib.crc32(form.text.encode()), 0xA1])
    records = np.zeros(n, ALIAS_RECORD)
    mant = rng.integers(0, 1 << 64, (n, 8), dtype=np.uint64, endpoint=False)
    mant[:, 0], mant[:, 1] = a, b
    sexp = np.where(rng.random((n, 8)) < 0.5, rng.choice(_EXPONENTS, (n, 8)),
                    rng.integers(0, 1 << 16, (n, 8)))
    records["b"], records["regs"]["mant"], records["regs"]["sexp"] = b, mant, sexp
    records["free"] = rng.integers(0, 256, n)
    records["top"] = rng.integers(0, 8, n)
    return records


def _wide(mant: np.ndarray, sexp: np.ndarray) -> np.ndarray:
    """80-bit values as Python ints (an object array) from significands and sign/exponents."""
    return (sexp.astype(object) << 64) | mant.astype(object)


def _aliasing_on_host(form: mmx_host.MmxForm, records: np.ndarray) -> dict[str, np.ndarray]:
    raw = records.view(np.uint8).reshape(len(records), -1).copy()
    done = mmx_aliasing_host(form.text)(raw).reshape(-1).view(ALIAS_RECORD)
    top = (done["fsw"].astype(np.int64) >> 11) & 7
    st_of = (np.arange(8) - top[:, None]) & 7  # R(j) is ST((j - TOP) mod 8)
    saved = done["saved"]
    physical = _wide(np.take_along_axis(saved["mant"], st_of, 1),
                     np.take_along_axis(saved["sexp"], st_of, 1))
    tags = done["ftw"].astype(np.int64)
    empty = sum((((tags >> (2 * j)) & 3) == 3).astype(np.int64) << j for j in range(8))
    out = {f"R{j}": physical[:, j] for j in range(8)}
    out |= {"fsw": done["fsw"], "tags": empty, "eax": done["rax"] & np.uint64(M32),
            "m64": done["b"]}
    return out


def _aliasing_in_pentsim(form: mmx_host.MmxForm, records: np.ndarray) -> dict[str, np.ndarray]:
    m = machine(mmx_text(form))
    st, g, memory = m.state, m.state.gpr, m.memory
    g[6] = SCRATCH
    regs = records["regs"]
    values = _wide(regs["mant"], regs["sexp"]).tolist()
    tags = [[TAG_EMPTY if free >> j & 1 else tag_of(v) for j, v in enumerate(row)]
            for row, free in zip(values, records["free"].tolist())]
    mants, sexps, after = [], [], []
    for mant, sexp, tag, top, b in zip(regs["mant"].tolist(), regs["sexp"].tolist(), tags,
                                       records["top"].tolist(), records["b"].tolist()):
        st.mant[:], st.sexp[:], st.tags[:] = mant, sexp, tag
        st.top, st.sw, st.mmx_since = top, 0, None  # as x87 code leaves it after EMMS/FNINIT
        g[0] = b & M32
        memory.write(SCRATCH + 8, 8, b)
        m.call()
        mants.append(st.mant[:])
        sexps.append(st.sexp[:])
        after.append((*st.tags, st.status_word(), g[0], memory.read(SCRATCH + 8, 8)))
    physical = _wide(np.array(mants, np.uint64), np.array(sexps, np.uint16))
    rest = np.array(after, np.uint64).reshape(len(records), 11)
    not_valid = ((rest[:, :8] != TAG_VALID) << np.arange(8)).sum(axis=1)
    out = {f"R{j}": physical[:, j] for j in range(8)}
    return out | {"fsw": rest[:, 8], "tags": not_valid, "eax": rest[:, 9], "m64": rest[:, 10]}


def mmx_aliasing(form: mmx_host.MmxForm, n: int, seed: int) -> Comparison:
    """`form` from n random x87 states, pentsim against FNSAVE on the host.

    Compared: all eight physical registers (80 bits: the SDM's rule is that an MMX write
    sets the register's sign/exponent to 0xFFFF and leaves the others alone), the whole FSW
    (TOP must become 0), EAX, and the memory operand's qword. The tags are compared as
    "registers whose tag pentsim does not hold as valid" against "registers the host holds
    empty": the SDM says every MMX instruction makes all tags valid (00), and a modern host
    computes the tags it saves from the register contents, so emptiness is all it can show.
    """
    records = aliasing_records(form, n, seed)
    inputs = {"a": records["regs"]["mant"][:, 0], "b": records["b"],
              "sexp0": records["regs"]["sexp"][:, 0], "free": records["free"],
              "top": records["top"]}
    pentsim = _aliasing_in_pentsim(form, records)
    return compare(mmx_text(form), inputs, pentsim, _aliasing_on_host(form, records))


# --- integer: one case per call -----------------------------------------------------------------


@dataclass(frozen=True)
class IntForm:
    """One integer form: what pentsim runs, what the host runs, and the `int_host` spec
    whose inputs it draws and whose model says which flags are defined.

    The model is asked only for its flag mask, never for values. The mask depends on the
    flag rule, the size and the count in CL, not on which registers hold the operands, so
    memory forms, AH forms and chains can use it unchanged; a form with an immediate count
    gives that count in place of CL.
    """

    text: str
    host: str
    spec: int_host.OpSpec
    size: int
    count: int | None = None

    def inputs(self, n: int, seed: int) -> int_host.Inputs:
        rng = np.random.default_rng([seed, zlib.crc32(self.text.encode()), self.size])
        return self.spec.inputs(rng, self.size, n)

    def flag_mask(self, eax: int, ecx: int, edx: int, eflags: int) -> int:
        """The EFLAGS bits this case defines."""
        ecx = ecx if self.count is None else self.count
        return self.spec.model(self.size, eax, ecx, edx, eflags).masks[3]


_PTR = {8: "byte", 16: "word", 32: "dword"}
_SCRATCH = "[esi]"  # pentsim's memory operand: ESI is SCRATCH
_RED_ZONE = "[rsp-16]"  # the host's: below the stack pointer in a leaf, safe from signals
_ARITH = ("add", "adc", "sub", "sbb", "and", "or", "xor", "cmp")
_SHIFTS = ("shl", "sal", "shr", "sar", "rol", "ror", "rcl", "rcr")
_DST_IN_MEMORY = (*_ARITH, "test", "inc", "dec", "neg", "not", *_SHIFTS, "shld", "shrd")
# TEST has no r, r/m form in pentsim's assembler (only r/m, r), so it is not here.
_SRC_IN_MEMORY = (*_ARITH, "imul", "mul", "imul_wide", "div", "idiv", "imul3 -128",
                  "imul3 305419896")


def _in_memory(spec: int_host.OpSpec, size: int, operand: str, where: str) -> str:
    """spec's snippet with operand {a} (the destination) or {c} (a source) in memory at
    `where`: the register's value is stored there first, and a destination is read back."""
    regs = dict(zip("acd", int_host.REGS[size]))
    mem = f"{_PTR[size]} ptr {where}"
    op = spec.asm.replace("{" + operand + "}", "{m}", 1).format(m=mem, **regs)
    reg = regs[operand]
    back = f"; mov {reg}, {mem}" if operand == "a" else ""
    return f"mov {mem}, {reg}; {op}{back}"


def _memory_forms() -> list[IntForm]:
    forms = []
    for names, operand in ((_DST_IN_MEMORY, "a"), (_SRC_IN_MEMORY, "c")):
        for name in names:
            spec = int_host.SPECS[name]
            forms += [IntForm(_in_memory(spec, size, operand, _SCRATCH),
                              _in_memory(spec, size, operand, _RED_ZONE), spec, size)
                      for size in spec.sizes]
    return forms


# Immediate counts: 0 (no flags change), 1 (its own encoding, and OF defined), the operand
# sizes, the largest, and 33, which the CPU masks to 1.
IMMEDIATE_COUNTS = (0, 1, 3, 8, 16, 31, 33)


def _immediate_forms() -> list[IntForm]:
    """Every shift, rotate and double shift by each immediate count instead of CL (SAL is
    SHL's encoding, so it is left out), except 16-bit double shifts whose masked count is
    over 16: their result is undefined."""
    forms = []
    for name in (*(shift for shift in _SHIFTS if shift != "sal"), "shld", "shrd"):
        spec = int_host.SPECS[name]
        for size in spec.sizes:
            for count in IMMEDIATE_COUNTS:
                if name in ("shld", "shrd") and size == 16 and count & 31 > 16:
                    continue
                asm = spec.asm.removesuffix("cl") + str(count)
                text = asm.format(**dict(zip("acd", int_host.REGS[size])))
                forms.append(IntForm(text, text, spec, size, count))
    return forms


_HIGH = (  # spec, size, text: AH, CH and DH are bits 15:8 of EAX, ECX and EDX
    *((name, 8, f"{name} ah, ch") for name in (*_ARITH, "test")),
    ("add", 8, "add al, ch"),
    ("xor", 8, "xor ah, cl"),
    ("sub", 8, "sub ch, dh"),
    *((name, 8, f"{name} ah") for name in ("inc", "dec", "neg", "not")),
    *((name, 8, f"{name} ah, cl") for name in _SHIFTS),
    ("mul", 8, "mul ch"),
    ("imul_wide", 8, "imul dh"),
    ("sete", 8, "sete ah"),
    ("setl", 8, "setl ch"),
    ("seta", 8, "seta dh"),
    ("movzx8", 32, "movzx eax, ch"),
    ("movzx8", 16, "movzx dx, ah"),
    ("movsx8", 32, "movsx eax, ah"),
    ("movsx8", 16, "movsx cx, dh"),
)

# Pairs whose second instruction meets the first one's pending lazy EFLAGS record: INC, DEC
# and the rotates keep bits of it; ADC and SBB read its CF; a shift by 0 leaves all of it.
_CHAINS = (
    ("add", "inc {d}"), ("sub", "dec {d}"), ("add", "adc {d}, {c}"), ("sub", "sbb {d}, {c}"),
    ("cmp", "rcl {d}, 1"), ("add", "rcr {d}, 1"), ("xor", "rol {d}, 1"), ("sub", "ror {d}, 1"),
    ("neg", "shl {d}, 0"),
)
# JE and JNE read ZF straight from a pending record's result for these producers.
_ZF_PRODUCERS = (*_ARITH, "test", "inc", "dec", "neg")
_JUMPS = tuple(f"mov {{d}}, 1; {jump} interp_taken; mov {{d}}, 0; interp_taken:"
               for jump in ("je", "jne"))


def _chain_forms() -> list[IntForm]:
    pairs = [*_CHAINS, *((p, jump) for p in _ZF_PRODUCERS for jump in _JUMPS)]
    forms = []
    for producer, consumer in pairs:
        spec = int_host.SPECS[producer]
        for size in spec.sizes:
            text = f"{spec.asm}; {consumer}".format(**dict(zip("acd", int_host.REGS[size])))
            forms.append(IntForm(text, text, spec, size))
    return forms


# Moves, exchanges and address arithmetic, which write no flags. Their spec is any flagless
# one (movzx8): it supplies operand inputs, and a mask of all six flags, which must not change.
_MOVES = ((8, "mov ah, ch"), (8, "mov cl, ah"), (8, "mov dh, al"), (8, "xchg ah, cl"),
          (8, "xchg ch, dh"), (16, "xchg ax, dx"), (16, "mov cx, ax"), (32, "xchg eax, ecx"),
          (32, "lea eax, [ecx+edx*4+7]"), (32, "lea ecx, [eax*8]"), (16, "lea ax, [ecx+edx-1]"))

HIGH_BYTE_FORMS = tuple(IntForm(text, text, int_host.SPECS[name], size)
                        for name, size, text in _HIGH)
INT_FORMS: tuple[IntForm, ...] = (
    *(IntForm(spec.snippet(size), spec.snippet(size), spec, size)
      for spec in int_host.SPECS.values() for size in spec.sizes),
    *_immediate_forms(),
    *_memory_forms(),
    *HIGH_BYTE_FORMS,
    *(IntForm(text, text, int_host.SPECS["movzx8"], size) for size, text in _MOVES),
    *_chain_forms(),
)


def int_compare(form: IntForm, inputs: int_host.Inputs) -> Comparison:
    """`form` for every input state: pentsim, one call per case, against `int_host.run`."""
    rec = int_host.run(form.host, inputs.eax, inputs.ecx, inputs.edx, inputs.eflags)
    m = machine(form.text)
    st, g = m.state, m.state.gpr
    g[6] = SCRATCH
    given = [rec[k].tolist() for k in ("eax", "ecx", "edx", "eflags")]
    outputs, masks = [], []
    for eax, ecx, edx, eflags in zip(*given):
        g[0], g[1], g[2] = eax, ecx, edx
        st.set_eflags(eflags)
        m.call()
        outputs.append((g[0], g[1], g[2], st.eflags()))
        masks.append(form.flag_mask(eax, ecx, edx, eflags))
    got = np.array(outputs, np.uint64).reshape(-1, 4).T
    names = ("eax", "ecx", "edx", "eflags")
    return compare(form.text, dict(zip(names, (rec[k] for k in names))), dict(zip(names, got)),
                   {k: rec["out_" + k] for k in names}, {"eflags": np.array(masks, np.uint64)})


# --- x87: a loop with FLDCW per case ----------------------------------------------------------

_A, _B, _CW, _SW, _R = x87_host.A, x87_host.B, x87_host.CW, x87_host.SW, x87_host.R
SW_AFTER = 36  # the status word once the stores have run: TOP 0 again, no stack fault
TOP, SF, SUMMARY = 0x3800, 0x0040, 0x8080  # SUMMARY: B and ES, clear while all are masked
ARITH_SW = x87_host.ARITH_FLAGS | TOP | SF | SUMMARY
COMPARE_SW = x87_host.COMPARE_FLAGS | TOP | SF | SUMMARY
AFTER_SW = TOP | SF | f80.IE


def _join(*parts: str) -> str:
    return "; ".join(p for p in parts if p)


@functools.cache
def x87_host_function(snippet: Snippet, stride: int = x87_host.STRIDE) -> HostFunction:
    """`x87_host.host_function` for any Snippet, which also stores the FSW after the stores."""
    prologue = _join("fnclex", f"fldcw word ptr [rdi+{_CW}]", snippet.loads)
    epilogue = _join("fnstsw ax", f"mov word ptr [rdi+{_SW}], ax", snippet.stores,
                     "fnstsw ax", f"mov word ptr [rdi+{SW_AFTER}], ax", "fninit")
    return HostFunction(prologue, snippet.op, epilogue, stride)


def x87_pentsim_body(snippet: Snippet) -> str:
    """The same record loop in pentsim's code. It starts with FNINIT where the host's loop
    ends each record with one, so the stack is empty there too."""
    body = _join("fninit", f"fldcw word ptr [rdi+{_CW}]", snippet.loads, snippet.op,
                 "fnstsw ax", f"mov word ptr [rdi+{_SW}], ax", snippet.stores,
                 "fnstsw ax", f"mov word ptr [rdi+{SW_AFTER}], ax")
    return body.replace("rdi", "esi")


@dataclass(frozen=True)
class X87Form:
    """One x87 form: its snippet, its inputs, the FSW bits compared right after it, and the
    (offset, bytes) fields compared after the stores (the snippet's result by default)."""

    name: str
    snippet: Snippet
    inputs: Callable[[random.Random, int], x87_host.Operands]
    flags: int = ARITH_SW
    results: tuple[tuple[int, int], ...] = ()
    image_bytes: int = 0  # a third input, at IMAGE_IN (FLDENV's and FRSTOR's images)
    stride: int = x87_host.STRIDE
    # For the transcendentals: (*operands, cw) -> (results, flags) from f80, which replace
    # the host's results and its MODEL_SW bits (see x87_compare)
    model: Callable[..., tuple[list[int | None], int]] | None = None

    @property
    def text(self) -> str:
        return self.snippet.op.replace("rdi", "esi")

    def fields(self) -> tuple[tuple[int, int], ...]:
        own = tuple((offset, nbytes) for offset, nbytes in
                    ((_R, self.snippet.r_bytes), (x87_host.R2, self.snippet.r2_bytes)) if nbytes)
        return own + self.results

    def records(self, n: int, seed: int) -> tuple[np.ndarray, dict[str, list[int]]]:
        """n records, cycling through every control word, and their inputs by name."""
        rng = random.Random(f"{seed}:{self.name}")
        operands = self.inputs(rng, n)
        words = x87_host.CONTROL_WORDS
        cws = [words[i % len(words)] | x87_host.EXCEPTION_MASKS for i in range(n)]
        records = np.zeros((n, self.stride), np.uint8)
        records[:, _CW : _CW + 2] = x87_host._column(cws, 2)
        slots = ((_A, self.snippet.a_bytes, "a"), (_B, self.snippet.b_bytes, "b"),
                 (IMAGE_IN, self.image_bytes, "image"))
        given = {"cw": cws}
        for (offset, nbytes, name), values in zip(slots, operands):
            records[:, offset : offset + nbytes] = x87_host._column(values, nbytes)
            given[name] = values
        return records, given


MODEL_SW = x87_host.ARITH_FLAGS | f80.C2


def x87_compare(form: X87Form, n: int, seed: int) -> Comparison:
    """`form` over n records: pentsim's loop against the host's, on the same bytes.

    With a `model` (the transcendentals, whose last bits the host's microcode rounds its
    own way), the expected results and the MODEL_SW status bits come from f80, which
    tests/isa/test_f80_transcendental.py checks against an independent computation; the
    rest (TOP, SF, ES, B, the stack after the stores) still comes from the host.
    """
    records, given = form.records(n, seed)
    host = x87_host_function(form.snippet, form.stride)(records.copy())
    pentsim = run_loop(x87_pentsim_body(form.snippet), records)

    def columns(done: np.ndarray) -> dict[str, np.ndarray]:
        out = {f"[{offset}]": np.array(x87_host._read(done, offset, nbytes), dtype=object)
               for offset, nbytes in form.fields()}
        out["fsw"] = done[:, _SW : _SW + 2].copy().view("<u2")[:, 0]
        out["fsw after stores"] = done[:, SW_AFTER : SW_AFTER + 2].copy().view("<u2")[:, 0]
        return out

    expected = columns(host)
    if form.model is not None:
        _apply_model(form, given, expected)
    inputs = {k: np.array(v, dtype=object) for k, v in given.items()}
    masks = {"fsw": np.uint16(form.flags), "fsw after stores": np.uint16(AFTER_SW)}
    return compare(form.text, inputs, columns(pentsim), expected, masks)


def _apply_model(form: X87Form, given: dict[str, list[int]], expected: dict) -> None:
    """Put f80's results and status bits into the expected columns, case by case."""
    names = [f"[{offset}]" for offset, _ in form.fields()]
    operands = [given[k] for k in ("a", "b") if k in given]
    fsw = expected["fsw"].astype(np.int64)
    after = expected["fsw after stores"].astype(np.int64)
    for i, cw in enumerate(given["cw"]):
        args = [column[i] for column in operands]
        results, flags = form.model(*args, cw)
        if results[0] is None:  # nothing pushed: ST(0) is the operand, ST(1) stays empty
            results = [args[0], f80.INDEFINITE]
        for name, value in zip(names, results, strict=True):
            expected[name][i] = value
        fsw[i] = (fsw[i] & ~MODEL_SW) | (flags & MODEL_SW)
        # IE is sticky: after the stores it is the op's, or a stack fault's (SF with it)
        stack_fault = after[i] & SF
        after[i] = (after[i] & ~f80.IE) | (flags & f80.IE) | (f80.IE if stack_fault else 0)
    expected["fsw"] = fsw.astype(np.uint16)
    expected["fsw after stores"] = after.astype(np.uint16)


_LOAD_A87 = f"fld tbyte ptr [rdi+{_A}]"
_LOAD_BA87 = f"fld tbyte ptr [rdi+{_B}]; {_LOAD_A87}"  # ST(0) = A, ST(1) = B
_STORE_R87 = f"fstp tbyte ptr [rdi+{_R}]"
_POP87 = "fstp st(0)"
_ARITH87 = ("fadd", "fsub", "fsubr", "fmul", "fdiv", "fdivr")
_CASES = {case.op: case for case in x87_host.CASES}


def _with(second: Callable[[random.Random, int], list[int]]):
    """Inputs: an extended ST(0) and a second operand drawn by `second`."""
    return lambda rng, n: (x87_host.ext_values(rng, n), second(rng, n))


_SINGLES = _with(lambda rng, n: x87_host.ieee_bits(rng, n, 8, 23))
_DOUBLES = _with(lambda rng, n: x87_host.ieee_bits(rng, n, 11, 52))
_MEMORY87 = ((4, "dword", _SINGLES, "m32"), (8, "qword", _DOUBLES, "m64"))


def _from_x87_host() -> list[X87Form]:
    """Every x87_host snippet, with its inputs."""
    return [X87Form(name, snippet, _CASES[name].inputs,
                    COMPARE_SW if _CASES[name].flags == x87_host.COMPARE_FLAGS else ARITH_SW)
            for name, snippet in x87_host.SNIPPETS.items()]


def _arith_forms() -> list[X87Form]:
    """FADD..FDIVR as ST(1) op= ST(0), popping, and with m32/m64 sources; FIADD and co."""
    forms = []
    for op in _ARITH87:
        into_st1 = Snippet(_LOAD_BA87, f"{op} st(1), st(0)", f"{_POP87}; {_STORE_R87}", 10, 10, 10)
        popping = Snippet(_LOAD_BA87, f"{op}p st(1), st(0)", _STORE_R87, 10, 10, 10)
        forms += [X87Form(f"{op}_st1_st0", into_st1, x87_host.ext_pairs),
                  X87Form(f"{op}p", popping, x87_host.ext_pairs)]
        for nbytes, size, inputs, suffix in _MEMORY87:
            source = Snippet(_LOAD_A87, f"{op} {size} ptr [rdi+{_B}]", _STORE_R87, 10, nbytes, 10)
            forms.append(X87Form(f"{op}_{suffix}", source, inputs))
    for op, size, bits in (("fiadd", "dword", 32), ("fisub", "word", 16), ("fimul", "dword", 32)):
        source = Snippet(_LOAD_A87, f"{op} {size} ptr [rdi+{_B}]", _STORE_R87, 10, bits // 8, 10)
        forms.append(X87Form(f"{op}_m{bits}", source,
                             _with(lambda rng, n, bits=bits: x87_host.ints(rng, n, bits))))
    return forms


def _other_forms() -> list[X87Form]:
    """The compares x87_host lacks, FLD1/FLDZ, FSTP m80, FLD/FSTP ST(1) and FXCH."""
    forms = [
        X87Form("fcomp", Snippet(_LOAD_BA87, "fcomp st(1)", _POP87, 10, 10, 0),
                x87_host.ext_pairs, COMPARE_SW),
        X87Form("fcompp", Snippet(_LOAD_BA87, "fcompp", "", 10, 10, 0),
                x87_host.ext_pairs, COMPARE_SW),
        X87Form("fcomp_m64", Snippet(_LOAD_A87, f"fcomp qword ptr [rdi+{_B}]", "", 10, 8, 0),
                _DOUBLES, COMPARE_SW),
    ]
    for nbytes, size, inputs, suffix in _MEMORY87:
        source = Snippet(_LOAD_A87, f"fcom {size} ptr [rdi+{_B}]", _POP87, 10, nbytes, 0)
        forms.append(X87Form(f"fcom_{suffix}", source, inputs, COMPARE_SW))
    forms += [X87Form(op, Snippet("", op, _STORE_R87, 0, 0, 10), lambda rng, n: ())
              for op in ("fld1", "fldz")]
    fld_st1 = Snippet(_LOAD_BA87, "fld st(1)", f"{_STORE_R87}; {_POP87}; {_POP87}", 10, 10, 10)
    fxch = Snippet(_LOAD_BA87, "fxch st(1)", f"{_STORE_R87}; fstp tbyte ptr [rdi+{_A}]",
                   10, 10, 10)
    return forms + [
        X87Form("fstp_m80", Snippet(_LOAD_A87, f"fstp tbyte ptr [rdi+{_R}]", "", 10, 0, 10),
                lambda rng, n: (x87_host.ext_values(rng, n),)),
        X87Form("fld_st1", fld_st1, x87_host.ext_pairs),
        X87Form("fstp_st1", Snippet(_LOAD_BA87, "fstp st(1)", _STORE_R87, 10, 10, 10),
                x87_host.ext_pairs),
        X87Form("fxch", fxch, x87_host.ext_pairs, results=((_A, 10),)),
    ]


# --- x87 state: the environment and save images ----------------------------------------------
# A record of IMAGE_STRIDE bytes: the usual fields, the image an instruction stores at
# IMAGE_OUT (FNSTENV's 28 bytes, FNSAVE's 108), and an image to load at IMAGE_IN. Bytes 12..25
# of an image hold the last instruction's address, opcode and operand address, which pentsim
# does not record (it stores 0 there), so they are left out of the comparison.

IMAGE_OUT, IMAGE_IN, IMAGE_STRIDE = 80, 192, 304
_FILL = "; ".join(f"fld tbyte ptr [rdi+{_A if k % 2 else _B}]" for k in range(8)) + \
    f"; fninit; fldcw word ptr [rdi+{_CW}]"  # every physical register holds A or B, all empty
_STENV = f"fnstenv [rdi+{IMAGE_OUT}]"
_SAVE = f"fnsave [rdi+{IMAGE_OUT}]"


def _image(nbytes: int) -> tuple[tuple[int, int], ...]:
    """The compared parts of a stored image: around the pointer bytes 12..25."""
    return ((IMAGE_OUT, 12), (IMAGE_OUT + 26, nbytes - 26))


def environment_images(rng: random.Random, n: int, registers: bool) -> list[int]:
    """Images for FLDENV (28 bytes) or FRSTOR (108): any CW with the exceptions masked, any
    SW but ES and B (a pending exception would be delivered), any tag word and pointers,
    and for FRSTOR eight registers from the whole operand mix."""
    out = []
    for _ in range(n):
        cw = rng.getrandbits(16) | x87_host.EXCEPTION_MASKS
        sw = rng.getrandbits(16) & ~0x8080
        words = [rng.getrandbits(16) << 16 | cw, rng.getrandbits(16) << 16 | sw,
                 rng.getrandbits(32), *(rng.getrandbits(32) for _ in range(4))]
        image = sum(w << 32 * k for k, w in enumerate(words))
        if registers:
            image |= sum(v << (224 + 80 * j) for j, v in enumerate(x87_host.ext_values(rng, 8)))
        out.append(image)
    return out


def _state_form(name: str, loads: str, op: str, stores: str, inputs, image_out: int,
                image_in: int = 0, r_bytes: int = 0) -> X87Form:
    snippet = Snippet(loads, op, stores, 10, 10, r_bytes)
    return X87Form(name, snippet, inputs, ARITH_SW | COMPARE_SW, _image(image_out),
                   image_in, IMAGE_STRIDE)


def _state_forms() -> list[X87Form]:
    """FNSTENV, FNSAVE, FLDENV, FRSTOR, FFREE, FINCSTP, FDECSTP, FNCLEX and FNOP, each seen
    through the image it (or an FNSTENV after it) stores. The loads leave A and B on a stack
    whose other registers hold A or B too but are empty, so the tag word has every kind."""
    pairs = x87_host.ext_pairs
    stack = f"{_FILL}; fld tbyte ptr [rdi+{_B}]; fld tbyte ptr [rdi+{_A}]"
    flagged = f"{stack}; fld st(0); fdiv st(0), st(2)"  # some exception flags and C1
    with_image = {
        regs: (lambda rng, n, regs=regs: (*pairs(rng, n), environment_images(rng, n, regs)))
        for regs in (False, True)
    }
    forms = [
        _state_form("fnstenv", flagged, _STENV, f"fnstcw word ptr [rdi+{_R}]", pairs, 28,
                    r_bytes=2),
        _state_form("fstenv", flagged, f"fstenv [rdi+{IMAGE_OUT}]",
                    f"fnstcw word ptr [rdi+{_R}]", pairs, 28, r_bytes=2),
        _state_form("fnsave", f"{flagged}; fdecstp", _SAVE, f"fnstcw word ptr [rdi+{_R}]",
                    pairs, 108, r_bytes=2),
        _state_form("fsave", flagged, f"fsave [rdi+{IMAGE_OUT}]",
                    f"fnstcw word ptr [rdi+{_R}]", pairs, 108, r_bytes=2),
        _state_form("fldenv", stack, f"fldenv [rdi+{IMAGE_IN}]", _STENV, with_image[False],
                    28, 28),
        _state_form("frstor", stack, f"frstor [rdi+{IMAGE_IN}]", _SAVE, with_image[True],
                    108, 108),
    ]
    for op in ("ffree st(1)", "ffree st(5)", "fincstp", "fdecstp", "fnclex", "fclex", "fnop"):
        forms.append(_state_form(op.replace(" ", "_"), flagged, op, _STENV, pairs, 28))
    return forms


def _transcendental_forms() -> list[X87Form]:
    """FSIN … FYL2XP1 over the whole operand mix (specials, out-of-range operands, every
    magnitude), with f80 as the model of their results (see x87_compare)."""
    out = []
    for form in transcendental_forms.FORMS:
        snippet = x87_host.TRANSCENDENTAL_SNIPPETS[form.name]
        inputs = x87_host.ext_pairs if snippet.b_bytes else _values_only
        out.append(X87Form(form.name, snippet, inputs, ARITH_SW | f80.C2, model=form.model))
    return out


def _values_only(rng: random.Random, n: int) -> x87_host.Operands:
    return (x87_host.ext_values(rng, n),)


X87_FORMS: tuple[X87Form, ...] = tuple(_from_x87_host() + _arith_forms() + _other_forms()
                                       + _state_forms() + _transcendental_forms())
