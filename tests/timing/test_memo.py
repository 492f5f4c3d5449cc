"""Memoized timing (pentsim/timing/memo.py) is invisible: every report is the one the full
model gives without it.

The expected values are the unmemoized model's own output on the same Trace: memoization
claims to be an exact shortcut, so the only right answer is the long way's. Compared are
the Timeline's every row (step, instruction, pipe, clock, duration, partner, stalls with
their details, why not paired) and its end, and for the listings the report text (summary,
per-instruction table, U/V timeline) and the pentsim.report/1 JSON, cold and warm, on the
P55C and (where the code has no MMX) the P54C, for: every runnable listing in asm/ with
random inputs, every texture pass of passes.asm and variants.asm over small renders, and
random programs (hypothesis) with loops, calls, data-dependent branches, misaligned and
conflicting accesses, MMX, x87 with FLDCW, and random rules switched off.
test_memo_mutants.py shows that a key missing any one of its parts fails these checks.
"""

from __future__ import annotations

import ast
import inspect
import json
import random
import textwrap
import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pentsim import load
from pentsim.exec import Machine
from pentsim.exec.machine import Trace
from pentsim.isa.registers import GPR32
from pentsim.kernels.harness import KernelMachine, load_passes
from pentsim.kernels.scene import Scene
from pentsim.masm import assemble, assemble_text
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Program
from pentsim.reference import variants as tw
from pentsim.render.sampling import traced_twin
from pentsim.report.data import summaries
from pentsim.report.schema import report_json
from pentsim.report.text import summary_text, table_text, timeline_text
from pentsim.timing import MemoModel, Options, P55CModel, make_model, time_call
from pentsim.timing.memo import MemoTimeline
from pentsim.timing.operands import probes
from pentsim.timing.options import RULES
from pentsim.timing.p55c import MISALIGNED, _aligned
from tests.oracle.test_listings_unicorn import LISTINGS
from tests.timing import HEAD, buffer_regs

ROOT = Path(__file__).resolve().parents[2]


# ---- helpers -----------------------------------------------------------------------------
def rows(timeline) -> tuple[list[tuple], int]:
    """Everything a report reads from a Timeline: its rows and its end."""
    return list(timeline.records), timeline.end


def report(timeline, warm: bool) -> tuple[str, str]:
    """The text `pentsim report --timeline` prints and the JSON `--json` prints."""
    parts = []
    for s in summaries(timeline):
        parts += [summary_text(s), table_text(s)]
    parts.append(timeline_text(timeline, 1 << 30))
    return "\n".join(parts), json.dumps(report_json(timeline, warm), indent=2)


def time_both(traces: Sequence[Trace], program: Program, options: Options,
              model=None) -> tuple[list, list, MemoModel]:
    """Time `traces` in order on one unmemoized model and one memoized one (`model`, by
    default a MemoModel), as a render does: the rows and end of each, and the memo model."""
    plain = P55CModel(program, Options(**{**options.__dict__, "memo": False}))
    memo = model or MemoModel(program, options)
    return [rows(plain.run(t)) for t in traces], [rows(memo.run(t)) for t in traces], memo


class Recorder(KernelMachine):
    """A KernelMachine that runs every call with a Trace and keeps the Traces in order."""

    def __init__(self, fmt: str = "565", program: Program | None = None,
                 buffers: Sequence[tuple[str, int]] = ()):
        super().__init__(fmt, program)
        for name, size in buffers:
            self.machine.add_buffer(name, size)
        self.machine = traced_twin(self.machine)
        self.traces: list[Trace] = []

    def call(self, entry: str, args: Sequence[int]) -> None:
        result = self.machine.call(entry, [int(a) & 0xFFFFFFFF for a in args])
        self.steps += result.steps
        self.traces.append(result.trace)


# ---- every listing in asm/ -----------------------------------------------------------------
def _listing_calls(entry: str, cases: int = 2):
    path, inputs = LISTINGS[entry]
    rng = np.random.default_rng(zlib.crc32(entry.encode()))
    for _ in range(cases):
        memory, args = inputs(rng)
        regs = {n: int(rng.integers(0, 1 << 32)) for n in GPR32 if n != "esp"}
        yield load(ROOT / path), memory, args, regs


@pytest.mark.parametrize("cpu", ["p55c", "p54c"])
@pytest.mark.parametrize("label", sorted(LISTINGS))
def test_listing_reports_are_the_same_with_and_without_memo(label, cpu):
    entry = label.split()[0]  # "zbuf_part2 (tuned)": the entry of another listing's copy
    for program, memory, args, regs in _listing_calls(label):
        for warm in (False, True):
            got = []
            for memo in (False, True):
                try:
                    timeline, _ = time_call(program, entry, "full",
                                            Options(cpu=cpu, memo=memo), warm, regs, memory,
                                            args)
                except PentsimError as e:  # the P54C has no MMX
                    assert cpu == "p54c" and "no MMX" in str(e)
                    return
                got.append((rows(timeline), report(timeline, warm)))
            assert got[0] == got[1], f"{label} {cpu} warm={warm}"


# ---- every texture pass ------------------------------------------------------------------
RENDERS = [Scene("noise", 24, 5, octaves=1), Scene("fbm", 24, 5, octaves=2),
           Scene("wood", 24, 5, variant="linear"), Scene("wood", 40, 5, variant="sqrt"),
           Scene("marble", 40, 6), Scene("marble", 40, 4, fmt="555", zbuffer=True),
           Scene("wood", 70, 3, perspective=True), Scene("marble", 70, 3, perspective=True),
           Scene("fbm", 70, 3, perspective=True, zbuffer=True)]


@pytest.mark.parametrize("scene", RENDERS, ids=lambda s: f"{s.texture}-{s.width}x{s.height}"
                         f"{'-persp' if s.perspective else ''}{'-z' if s.zbuffer else ''}")
def test_texture_pass_rows_are_the_same_with_and_without_memo(scene):
    recorder = Recorder(scene.fmt, load_passes())
    recorder.render(scene)
    plain, memo, model = time_both(recorder.traces, recorder.machine.program, Options())
    assert plain == memo
    assert model.stats.hit_rate > 0.5  # the rows above came mostly from the memo


def test_variant_pass_rows_are_the_same_with_and_without_memo():
    program = assemble(ROOT / "asm/kernels/variants/variants.asm")
    recorder = Recorder("565", program, [("memoParams", 48)])
    block = recorder.machine.address("memoParams")
    scene = Scene("marble", 64, 3, perspective=True, alpha=1.2, angle=0.3)
    for y in range(scene.height):
        recorder.machine.write(block, tw.params_block(tw.divide_params(scene, y, 0)))
        recorder.call("marblePassDivideMMX", [block, 64, recorder.screen, 3])
        recorder.call("woodPassDivideMMX", [block, 40, recorder.screen, 2, 1])
        span = Scene("marble", 64, 3).row_spans(y)[0]
        recorder.call("marblePassEveryMMX", [*span.args(False), 64, recorder.screen, 3])
        recorder.call("woodPassEveryMMX", [*span.args(False), 33, recorder.screen, 2, 0])
    for cpu_options in (Options(), Options(disabled=frozenset({"decode.fifo"}))):
        plain, memo, _ = time_both(recorder.traces, program, cpu_options)
        assert plain == memo


# ---- random programs -------------------------------------------------------------------------
INTEGER = ["add eax, ebx", "sub edx, eax", "and ebx, 0FFh", "or eax, 3", "xor edx, ebx",
           "inc eax", "dec ebx", "shl edx, 3", "sar eax, 1", "lea ebx, [esi+eax*2+4]",
           "mov eax, [esi+{d}]", "mov ebx, [esi+{d}]", "add eax, [esi+{d}]",
           "mov [edi+{d}], eax", "mov [edi+{d}], ebx", "add [edi+{d}], edx",
           "mov ax, [esi+{d}]", "add ax, bx", "mov dl, [esi+{d}]", "cmp eax, ebx",
           "test eax, eax", "push eax\n    pop ebx", "mov eax, [esi+{far}]",
           "mov edx, [esi+{far}]", "imul ebx", "nop", "call sub1",
           "push edx\n    call sub1\n    pop edx", "mov eax, [esp+4]"]
MMX = ["movq mm0, [esi+{d}]", "movq mm1, [esi+{far}]", "paddw mm1, mm0", "pmullw mm2, mm1",
       "pmulhw mm3, mm2", "psllw mm3, 2", "punpcklbw mm4, mm5", "paddd mm5, mm2",
       "movq [edi+{d}], mm1", "movq [edi+{d}], mm3", "movd eax, mm2", "pand mm0, mm4"]
X87 = [["fld qword ptr val", "fadd st, st(0)", "fstp qword ptr val"],
       ["fld qword ptr val", "fld qword ptr val", "fmul st, st(1)", "fxch st(1)",
        "fstp st", "fstp st"],
       ["fld qword ptr val", "fdiv qword ptr val", "fstp st"],
       ["fldcw word ptr cw24"], ["fldcw word ptr cw64"],
       ["fild dword ptr mydata", "fistp dword ptr mydata"],
       ["fld qword ptr [esi+{far}]", "fdiv qword ptr val", "fstp st"]]


def random_program(rng: random.Random, cpu: str) -> tuple[str, str]:
    """A loop over the buffer (ESI walks it by a random stride, so accesses are misaligned
    at times and, 4 KB apart, evict each other), with data-dependent branches, a call,
    MMX (P55C) and x87 code with FLDCW: (body, tail) for `tests.timing.listing`."""
    lines = [f"    mov ecx, {rng.randint(2, 14)}", "top:"]
    labels = 0
    for _ in range(rng.randint(1, 14)):
        pick = rng.random()
        if pick < 0.12:
            lines += [f"    test eax, {rng.choice([1, 2, 4, 8])}", f"    jz skip{labels}",
                      *(f"    {_fill(rng, rng.choice(INTEGER))}" for _ in range(rng.randint(1, 3))),
                      f"skip{labels}:"]
            labels += 1
        elif pick < 0.35 and cpu == "p55c":
            lines.append(f"    {_fill(rng, rng.choice(MMX))}")
            if rng.random() < 0.15:
                lines.append("    emms")
        elif pick < 0.45:
            lines += [f"    {_fill(rng, line)}" for line in rng.choice(X87)]
        else:
            lines.append(f"    {_fill(rng, rng.choice(INTEGER))}")
    lines += [f"    add esi, {rng.randint(1, 40)}", "    add eax, ecx", "    dec ecx",
              "    jnz top"]
    if cpu == "p55c" and rng.random() < 0.5:
        lines.append("    emms")
    return "\n".join(lines), "sub1:\n    add eax, 7\n    ret"


def _fill(rng: random.Random, text: str) -> str:
    return text.format(d=rng.randrange(0, 72), far=rng.choice([4096, 8192, 12288, 16384]))


def run_random(seed: int, cpu: str, disabled: frozenset[str], warm: bool,
               model_class=MemoModel) -> tuple[tuple, tuple, MemoModel]:
    """Time one random program's call (`random_program(Random(seed))`) without and with
    memo (a `model_class` model): the rows and end of each, and the memo model."""
    rng = random.Random(seed)
    body, tail = random_program(rng, cpu)
    text = f"{HEAD}{body}\n    ret\n{tail}\nf ENDP\nEND f\n"
    program = assemble_text(text, "random.asm")
    options = Options(cpu=cpu, disabled=disabled)
    regs = {**buffer_regs(program), "eax": rng.randrange(1 << 32), "ebx": rng.randrange(1 << 32)}
    traces = _traces(program, regs, warm)
    plain, memo, model = time_both(traces, program, options, model_class(program, options))
    return plain[-1], memo[-1], model


def _traces(program: Program, regs: dict, warm: bool) -> list[Trace]:
    """One call of `f` (two with `warm`) on one machine, with the operand probes the
    model reads (`pentsim.timing.operands`)."""
    machine = Machine(program, trace=True, probes=probes(program))
    for name, value in regs.items():
        machine.set_register(name, value)
    return [machine.call("f", args=(0, 0, 0, 0)).trace for _ in range(2 if warm else 1)]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 1 << 30), cpu=st.sampled_from(["p55c", "p55c", "p54c"]),
       disabled=st.sets(st.sampled_from(sorted(RULES)), max_size=3), warm=st.booleans())
def test_random_programs_time_the_same_with_and_without_memo(seed, cpu, disabled, warm):
    plain, memo, _ = run_random(seed, cpu, frozenset(disabled), warm)
    assert plain == memo


def test_random_programs_hit_the_memo():
    """The random programs do exercise replay: their loops repeat blocks in equal states."""
    hits = steps = 0
    for seed in range(20):
        _, _, model = run_random(seed, "p55c", frozenset(), True)
        hits += model.stats.hit_steps
        steps += model.stats.steps
    assert hits > 0.3 * steps


# ---- what memoization rests on -------------------------------------------------------------
def test_every_attribute_a_run_sets_is_in_the_pipeline_state_or_run_data():
    """`P55CModel.pipeline_state` must hold everything a run changes: a new attribute set
    in `_reset_run` (or only during a run) must be added there, or to RUN_DATA with a
    reason, before memoization can stay exact."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(P55CModel)))
    made_in: dict[str, set[str]] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef):
            for sub in ast.walk(node):
                targets = sub.targets if isinstance(sub, ast.Assign) else \
                    [sub.target] if isinstance(sub, ast.AugAssign | ast.AnnAssign) else []
                for t in targets:
                    for name in ast.walk(t):
                        if isinstance(name, ast.Attribute) and \
                                isinstance(name.value, ast.Name) and name.value.id == "self":
                            made_in.setdefault(name.attr, set()).add(node.name)
    constructed = {a for a, where in made_in.items() if "__init__" in where}
    reset = {a for a, where in made_in.items() if "_reset_run" in where}
    assert reset == set(P55CModel.PIPELINE_STATE) | set(P55CModel.RUN_DATA)
    during_runs = {a for a, where in made_in.items()
                   if where - {"__init__", "set_pipeline_state"}} - reset - constructed
    assert not during_runs, f"set during a run but not reset per run: {during_runs}"


def test_misalignment_depends_on_the_address_mod_8_only():
    """The model and memo.py look misalignment up in `MISALIGNED`, `_aligned` tabulated by
    address mod 8: the table must say what `_aligned` says at every address."""
    for size in range(1, 17):
        for address in range(4096):
            assert _aligned(address, size) == _aligned(address % 8, size), (address, size)
            assert MISALIGNED[size][address & 7] == (not _aligned(address, size))


def test_a_replayed_stall_names_its_own_access():
    # One block, run 12 times with ESI 3 bytes further each time: its dword read is
    # misaligned 3 times in 4, at a new address each time. Replays must name that address.
    # (The second call, timed here, goes on from ESI = buf + 36.)
    body = "    mov ecx, 12\ntop:\n    mov eax, [esi]\n    add esi, 3\n    dec ecx\n    jnz top"
    program = assemble_text(f"{HEAD}{body}\n    ret\nf ENDP\nEND f\n", "m.asm")
    traces = _traces(program, buffer_regs(program), warm=True)
    plain, memo, model = time_both(traces, program, Options())
    assert plain == memo
    timeline = model.run(traces[-1])
    details = [s.detail for r in timeline.records for s in r[6] if s.reason == "misaligned"]
    base = program.symbols["buf"].value
    assert details == [f"4-byte access at buf+{3 * i:#x} ({base + 3 * i:#010x}) is misaligned"
                       for i in range(12, 24) if i % 4]
    assert model.stats.hits > 0 and isinstance(timeline, MemoTimeline)
    assert any(entry.fixups for entry in model.memo.values())


def test_memo_is_the_full_models_default_and_can_be_switched_off():
    program = assemble_text(f"{HEAD}    nop\n    ret\nf ENDP\nEND f\n", "n.asm")
    assert type(make_model("full", program)) is MemoModel
    assert type(make_model("full", program, Options(memo=False))) is P55CModel
    assert type(make_model("pairing", program)).__name__ == "PairingModel"


def test_traces_whose_steps_leave_program_order_time_the_same():
    """pentsim.schedule times a block's instructions in permuted orders (BlockTimer): such
    a Trace does not run its blocks' instructions in order, and its steps are simulated,
    not taken for the block they start like."""
    from pentsim.schedule.timer import BlockTimer

    program = load(ROOT / "asm/article/zbuf_part2.asm")
    trace = Machine(program, trace=True).call("zbuf_part2").trace
    instrs = [program.instructions[i] for i, _, _ in trace.steps[:40]]
    accesses = [a for _, a, _ in trace.steps[:40]]
    rng = random.Random(11)
    orders = [rng.sample(range(40), 40) for _ in range(30)] + [list(range(40))] * 3
    timers = [BlockTimer(instrs, accesses, Options(memo=memo)) for memo in (False, True)]
    assert type(timers[1].model) is MemoModel
    assert [timers[0].clocks(o) for o in orders] == [timers[1].clocks(o) for o in orders]
