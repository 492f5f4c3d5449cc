"""A memo key that leaves out any one of its parts makes the memo checks fail.

Each mutant is the MemoModel with one part of its key dropped. For a part of the events
(`_key`), the workloads of test_memo.py (random programs, a render) and a few written
here for the rarer events must show rows other than the unmemoized model's (or trip the
memo's own consistency checks). For a component of the pipeline state's normal form,
`_intern` lumps states that differ only there; one call is then timed three times from
chosen start states, twice from a base state and then from the base with that component
changed to a value the call's first block must wait for: the mutant replays the block as
timed from the base, the unmemoized model does not (and the real MemoModel agrees with it,
from either state).

(The key also carries how many lines a data access missed, where the model only asks
whether it missed; that part is exact but not needed, so it has no mutant.)
"""

from __future__ import annotations

import pytest

from pentsim.exec.machine import Trace
from pentsim.kernels.harness import load_passes
from pentsim.kernels.scene import Scene
from pentsim.masm import assemble_text
from pentsim.timing import MemoModel, Options
from pentsim.timing.p55c import P55CModel
from tests.timing import HEAD, buffer_regs
from tests.timing.test_memo import Recorder, _traces, run_random, time_both

# The events tuple: (data, code, answer, banks, facts); data entries (access, missed,
# misaligned).
EVENT_MUTANTS = {
    "block end": lambda block, state, e: ((*block[:2], 0), state, e),
    # only whether the Trace ends there, not which instruction follows (the branch's
    # "cannot pair after a branch" names it)
    "successor": lambda block, state, e: ((*block[:2], block[2] < 0), state, e),
    "entry state": lambda block, state, e: (block, 0, e),
    "data events": lambda block, state, e: (block, state, ((),) + e[1:]),
    "misalignment": lambda block, state, e: (
        block, state, (tuple((p, m, False) for p, m, _ in e[0] if m),) + e[1:]),
    "code misses": lambda block, state, e: (block, state, (e[0], ()) + e[2:]),
    "prediction": lambda block, state, e: (block, state, e[:2] + (None,) + e[3:]),
    "bank conflicts": lambda block, state, e: (block, state, e[:3] + ((),) + e[4:]),
    "FLDCW loads": lambda block, state, e: (block, state, e[:4] + (e[4][1:],)),
    "operand notes": lambda block, state, e: (block, state, e[:4] + (e[4][:1],)),
}


def event_mutant(name: str) -> type[MemoModel]:
    drop = EVENT_MUTANTS[name]

    class Mutant(MemoModel):
        def _key(self, block, state, events):
            return drop(block, state, events)

    return Mutant


# Programs for events the random programs seldom show.
WRITTEN = {
    # one FLDCW loads the precisions 64, 24, 24, 64, 24, 24 in turn, so the loop body is
    # entered with precision 24 before both a 24 and a 64 (the FDIV after it follows)
    "fldcw": ("    mov ecx, 6\ntop:\n    fldcw word ptr cwseq[ecx*2]\n"
              "    fld qword ptr val\n    fdiv qword ptr val\n    fstp st\n    dec ecx\n"
              "    jnz top"),
    # the dividend is 0, 1.5, 1.5, 0, 1.5, 1.5 in turn: a zero one finishes early
    "notes": ("    mov ecx, 6\ntop:\n    fld qword ptr dividends[ecx*8]\n"
              "    fdiv qword ptr val\n    fstp st\n    dec ecx\n    jnz top"),
}
SEQUENCE = "cwseq DW 0, 007Fh, 007Fh, 037Fh, 007Fh, 007Fh, 037Fh\n" \
    "dividends REAL8 0.0, 1.5, 1.5, 0.0, 1.5, 1.5, 0.0\n"
# A loop whose body ends with a JNZ issued alone in U (ADD / SAR+DEC / JNZ): mid-trace
# the row says why nothing paired with it; as the last step of a Trace, nothing.
LOOP = "    mov ecx, 5\ntop:\n    add eax, ecx\n    sar eax, 1\n    dec ecx\n    jnz top"


def _program(body: str):
    head = HEAD.replace(".CODE", SEQUENCE + ".CODE")
    return assemble_text(f"{head}{body}\n    ret\nf ENDP\nEND f\n", "written.asm")


def _written(body: str, model_class: type[MemoModel]) -> bool:
    program, options = _program(body), Options()
    traces = _traces(program, buffer_regs(program), warm=True)
    plain, memo, _ = time_both(traces, program, options, model_class(program, options))
    return plain != memo


def _cut_loop(model_class: type[MemoModel]) -> bool:
    """LOOP's call, twice, then a Trace of it cut after the body's third run: there the
    body is the last block, entered in the state its second and third runs had before."""
    program, options = _program(LOOP), Options()
    traces = _traces(program, buffer_regs(program), warm=True)
    ends = [k for k, (i, _, _) in enumerate(traces[-1].steps)
            if program.instructions[i].mnemonic.startswith("j")]
    cut = Trace(program, traces[-1].steps[:ends[2] + 1], traces[-1].start_cw)
    plain, memo, _ = time_both([*traces, cut], program, options, model_class(program, options))
    assert memo[-1][0][-1][7] is None  # the cut's last row: nothing after it to pair
    return plain != memo


def _render(model_class: type[MemoModel]) -> bool:
    recorder = Recorder("565", load_passes())
    recorder.render(Scene("marble", 40, 6))
    program, options = recorder.machine.program, Options()
    plain, memo, _ = time_both(recorder.traces, program, options, model_class(program, options))
    return plain != memo


def caught(model_class: type[MemoModel]) -> bool:
    """Whether some workload's rows differ from the unmemoized model's (or the memo's
    consistency checks fail)."""
    try:
        if any(_written(body, model_class) for body in WRITTEN.values()):
            return True
        if _cut_loop(model_class):
            return True
        for seed in range(60):
            for cpu, disabled in (("p55c", frozenset()), ("p54c", frozenset()),
                                  ("p55c", frozenset({"decode.fifo"}))):
                plain, memo, _ = run_random(seed, cpu, disabled, seed % 2 == 0, model_class)
                if plain != memo:
                    return True
        return _render(model_class)
    except AssertionError:
        return True


def test_the_workloads_pass_unmutated():
    assert not caught(MemoModel)


@pytest.mark.parametrize("name", sorted(EVENT_MUTANTS))
def test_a_key_without_this_event_part_is_caught(name):
    assert caught(event_mutant(name))


# ---- the pipeline state's parts ------------------------------------------------------------
def state_mutant(part: int) -> type[MemoModel]:
    class Mutant(MemoModel):
        def _intern(self, form):
            lumped = (*form[:part], None, *form[part + 1:])
            state = self.states.get(lumped)
            if state is None:
                state = self.states[lumped] = len(self.forms)
                self.forms.append(form)
            return state

    return Mutant


def started(model_class: type[P55CModel]) -> type[P55CModel]:
    """`model_class` whose runs start from the normal form in `start` (None: as reset)."""
    class Started(model_class):  # type: ignore[misc, valid-type]
        start: tuple | None = None

        def _reset_run(self, trace):
            super()._reset_run(trace)
            if self.start is not None:
                self.set_pipeline_state(self.start, 0, 0)

    return Started


STATE_PARTS = ("precision", "ready", "late", "penalty", "prev_writes", "fp_ready", "fp_free",
               "last_fmul", "last_fp_end", "multiplier_free", "divider_free", "top",
               "after_emms", "last_mode", "write_buffers", "decoder")
_ST0 = (3, -1, -1, -1, -1, -1, -1, -1)  # physical register 0 ready 3 clocks on
# part -> (the call's body, the changed value; or for `top`, a base change too)
STATE_CASES = {
    "precision": ("    fld qword ptr val\n    fdiv qword ptr val\n    fstp st", 24),
    "ready": ("    movq [edi], mm1", (("mm1", 0, 1),)),
    "late": ("    paddw mm0, mm1", (("mm1", 2, 1),)),
    "penalty": ("    nop", (4, "mispredicted JNE at line 1")),
    "prev_writes": ("    mov eax, [esi]", (("esi", False),)),
    "fp_ready": ("    fadd st, st(0)", _ST0),
    "fp_free": ("    fld qword ptr val\n    fstp st", 3),
    "last_fmul": ("    fld qword ptr val\n    fmul st, st(0)\n    fstp st", 0),
    "last_fp_end": ("    fnstsw ax", 0),
    "multiplier_free": ("    imul ebx", 5),
    "divider_free": ("    fld qword ptr val\n    fdiv qword ptr val\n    fstp st", 9),
    "top": ("    fadd st, st(0)", 7),  # from a base where physical 7 is pending
    "after_emms": ("    fld qword ptr val\n    fstp st", True),
    "last_mode": ("    paddw mm0, mm1", "x87"),
    "write_buffers": ("    mov [edi], eax", (20, 20, 20, 20)),
    "decoder": ("    nop", None),  # the decoder 3 clocks behind: set below
}


def _state_case(part: str, memo_class: type[MemoModel]) -> tuple[list, list]:
    """The third of three timings of one call (from the base state, the base, and the
    base with `part` changed) by the unmemoized model and by `memo_class`."""
    body, value = STATE_CASES[part]
    program = assemble_text(f"{HEAD}{body}\n    ret\nf ENDP\nEND f\n", f"{part}.asm")
    traces = _traces(program, buffer_regs(program), warm=True)
    i = STATE_PARTS.index(part)
    models = [started(P55CModel)(program, Options(memo=False)),
              started(memo_class)(program, Options())]
    base = list(_reset_form(models[0], traces[0]))
    if part == "top":
        base[STATE_PARTS.index("fp_ready")] = (-1,) * 7 + (3,)
    changed = list(base)
    if part == "decoder":
        dec, used, redirect, recent = base[i]
        changed[i] = (dec + 3, 0, redirect + 3, recent)
    else:
        changed[i] = value
    out = []
    for model in models:
        for start in (base, base, changed):
            model.start = tuple(start)
            timeline = model.run(traces[-1])
        out.append(list(timeline.records))
    return out[0], out[1]


def _reset_form(model: P55CModel, trace) -> tuple:
    model._reset_run(trace)
    return model.pipeline_state()


@pytest.mark.parametrize("part", STATE_PARTS)
def test_a_key_without_this_state_part_is_caught(part):
    plain, memo = _state_case(part, MemoModel)
    assert plain == memo  # from any of the three start states, the memo is exact
    plain, mutant = _state_case(part, state_mutant(STATE_PARTS.index(part)))
    assert plain != mutant


def test_the_state_parts_are_the_normal_forms():
    program = assemble_text(f"{HEAD}    nop\n    ret\nf ENDP\nEND f\n", "n.asm")
    model = P55CModel(program)
    assert len(_reset_form(model, _traces(program, {}, False)[0])) == len(STATE_PARTS)
