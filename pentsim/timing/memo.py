"""Exact memoized timing: the full model, block by block, each block simulated once per case.

The P5 issues in order, so the clocks of a basic block (a straight run of steps ending at a
control transfer, or at the end of the Trace) are a function of three things alone:

1. the block: its static instructions (its first instruction and length say which, once
   its steps are checked to run them in order, as a Trace of the interpreter does), and
   the instruction that follows it, or none when it ends the Trace (the reason on the last
   step names the next instruction, "cannot pair after a branch", or "end of trace");
2. the pipeline state on entry, `P55CModel.pipeline_state()`: every attribute `_reset_run`
   sets, in a normal form relative to the entry clock c0 (`P55CModel.PIPELINE_STATE`);
3. the outcomes of the block's address-dependent events, in order: the data cache's answer
   to each access (lines missed), each access's misalignment, the code cache's answer to
   each code-line read, the bank conflict of each pair whose halves both touch memory,
   the predictor's verdict on the final control transfer; and the run's facts about the
   block's steps (`Trace.cw_loads`: the control word an FLDCW loads; `Trace.notes`: an
   operand fact such as a zero divisor).

`MemoModel.run` walks the Trace block by block. For each it first plays the events on the
real caches and predictor, exactly as the model would (the same calls, in the same order:
program order within each structure), and builds the key from 1-3. On a hit it appends the
block's stored rows, shifted by the entry clock and step, and moves to the stored exit
state; it never touches the model's attributes. On a miss it puts the entry state back
into the model (`set_pipeline_state`) and lets the model issue the block
(`P55CModel.issue_steps`) with the caches and predictor replaced by stand-ins that return
the outcomes already played (and check that the model asks for the same accesses), then
stores the rows, the clocks and the exit state under the key.

Why a hit is the same as simulating
-----------------------------------
Simulating the block reads nothing but the block's steps, the model's static tables, the
pipeline state, the three structures' answers and the run's facts (read only at the
block's own steps, and in the key). Its results are the rows, the exit state and the
clocks. So it suffices that (a) equal normal forms make the simulation produce the same
rows and clocks (shifted by c0) and exit states with the same normal form, and (b) the
stored rows do not depend on anything outside the key.

(a) The normal form keeps every attribute exactly, relative to c0, except clocks that are
only ever compared with a slot's start (`x > start` or `x + d > start`). Slots start in
order, each at or after `self.clock` = c0, so once x + d <= c0 every later comparison is
false: such x are replaced by the cap c0 - d, for which the comparisons are false too. The
caps, each beside the comparison it rests on in `pipeline_state`: `ready` (store-early data:
`ready + 1 > start`) drops entries before c0; `fp_ready` caps at -1 (`ready + 1 > start`
for FST's data, `ready > start` otherwise), `fp_free`, `multiplier_free` and
`divider_free` at 0,
`last_fmul` at -2, `last_fp_end` at -4; the write buffers are a multiset (the earliest is
reused; which index holds it changes nothing), sorted, capped at 0. The decoder's redirect
is compared with the decoder's clock, which never decreases: a redirect not after it is
replaced by it. The FIFO decoder looks `window` steps back, the slot decoder `window` slots
back: the key holds those issue clocks (all of them while fewer exist). Everything a cap
changes is invisible to every later comparison, so the model restored from a normal form
(`set_pipeline_state`) and the model that simulated all along time every later slot alike
and reach, again, equal normal forms: (a) holds block after block, by induction.

(b) The rows hold clocks (stored relative to c0), steps (relative to the block's first),
static text, and stall details. A detail names only static facts, entry-state facts in the
key (such as the line of a register's writer) and, for misalignment and read misses, the
address of an access. Those addresses are not in the key: while a block is simulated each
access address is an `int` that formats as a marker of its position in the block
(`_Address`), so the stored detail says which access it names, and each replay writes the
address of that access into it. (The model formats addresses only with format specs, as
f-strings do, or names them through `Places.address`, which hands a stand-in to the
`PLACE` spec so that each replay names its own access by symbol; the tests that compare
every report with and without memoization would see an address taken any other way.)

What this leaves to simulation, every time: blocks with an instruction whose clocks the
model takes from the run's data (`TimingClass.data`: a REP string's iterations, PUSHA's
stack alignment, BSF/BSR's bits, CPUID's leaf) and, on the P54C, blocks holding an
instruction not yet executed
(the first-time pairing rule). The memo table lives as long as the model, so warm runs and
a render's scanlines share it; it stops growing at `MAX_ENTRIES` (later cases simulate).
Disabled rules change nothing above: a rule that is off only removes comparisons.
"""

from __future__ import annotations

from bisect import bisect_left
from collections.abc import Callable
from dataclasses import dataclass

from pentsim.exec.machine import Trace
from pentsim.masm.program import Program
from pentsim.timing.options import Options
from pentsim.timing.p55c import _BRANCHES, MISALIGNED, P55CModel, bank_conflict
from pentsim.timing.reasons import PLACE, AddressStandIn
from pentsim.timing.timeline import Stall, Timeline

MAX_ENTRIES = 20_000  # memo entries a model keeps (each holds a block's rows: a few KB)
_MARK = "\x00"  # brackets an access in a stall detail stored in the memo


@dataclass
class MemoStats:
    """What the memo did over a model's life: blocks and steps replayed or simulated."""

    blocks: int = 0
    hits: int = 0
    steps: int = 0
    hit_steps: int = 0

    @property
    def hit_rate(self) -> float:
        """Share of the steps whose rows came from the memo."""
        return self.hit_steps / self.steps if self.steps else 0.0


@dataclass(frozen=True, slots=True)
class _Entry:
    """A block's result for one key: rows relative to its entry, its clocks, its exit."""

    rows: tuple[tuple, ...]  # (instr, pipe, clock - c0, duration, partner - k0 or None,
    #                           stalls, unpaired), one per step
    fixups: tuple[tuple[int, tuple], ...]  # (row, its stalls, those naming accesses as
    #                                         (reason, clocks, parts): see `_template`)
    sources: tuple[tuple[int, int], ...]  # the accesses named: (step - k0, access index)
    clocks: int  # exit clock - c0
    exit: int  # the exit state's id


class _Address(AddressStandIn):
    """A data address that formats as a marker of its access position in the block."""

    def __new__(cls, value: int, position: int):
        self = super().__new__(cls, value)
        self.position = position
        return self

    def __format__(self, spec: str) -> str:
        return f"{_MARK}{self.position}:{spec}{_MARK}"

    def __str__(self) -> str:
        return format(self, "")

    __repr__ = __str__


class _DataReplay:
    """Stands in for the data cache while the model simulates a block: answers each access
    as the real cache already did, and checks that the model asks for the block's
    accesses in their order."""

    def __init__(self, accesses: list[tuple[int, int, bool]], missed: dict[int, int]):
        self.accesses, self.missed, self.next = accesses, missed, 0

    def _answer(self, address: int, size: int, write: bool) -> int:
        position = self.next
        if position >= len(self.accesses) or self.accesses[position] != (address, size, write):
            raise AssertionError(f"memo: the model accessed {address:#x}/{size} as the "
                                 f"block's access {position}")
        self.next += 1
        return self.missed.get(position, 0)

    def read(self, address: int, size: int) -> int:
        return self._answer(int(address), size, False)

    def write(self, address: int, size: int) -> int:
        return self._answer(int(address), size, True)


class _CodeReplay:
    """Stands in for the code cache while the model simulates a block (as _DataReplay)."""

    def __init__(self, reads: list[tuple[int, int, int, int]]):
        self.reads, self.next = reads, 0

    def read(self, address: int, size: int) -> int:
        if self.next >= len(self.reads) or self.reads[self.next][1:3] != (address, size):
            raise AssertionError(f"memo: the model fetched {address:#x}/{size} as the "
                                 f"block's code read {self.next}")
        self.next += 1
        return self.reads[self.next - 1][3]


class MemoModel(P55CModel):
    """The full model with its blocks memoized: the same Timeline, most blocks replayed.

    A block's events (`_play`) are a tuple (data, code, answer, banks, facts): the data
    accesses that missed or are misaligned as (access, lines missed, misaligned), the code
    reads that missed as (step, lines missed), the predictor's verdict on the final control
    transfer (None: none asked), the U steps of the pairs whose halves conflict in a bank
    (None while the block's pairs are unknown), and the run's facts about its steps (()
    when the run has none, else the FLDCWs' control words and the notes, each as (step,
    value)). Steps and accesses count from the block's first.
    """

    def __init__(self, program: Program, options: Options | None = None):
        super().__init__(program, options)
        self.memo: dict[tuple, _Entry] = {}  # (block, state id, events) -> entry
        self.states: dict[tuple, int] = {}  # normal form -> id
        self.forms: list[tuple] = []  # id -> normal form
        self.stats = MemoStats()
        self.block_length = _block_lengths(self.info)
        # (first instruction, steps) -> the block's pairs as (U, V) steps; whether the block
        # ends the Trace changes nothing here (its last step is a control transfer that
        # pairs, if at all, with the step before it)
        self.pairs: dict[tuple[int, int], tuple[tuple[int, int], ...]] = {}
        self.eligible: dict[tuple, list[int] | bool] = {}  # block -> its instructions
        self.code_reads: dict[tuple, tuple] = {}  # block -> its code reads after step 0
        self.code_fits = self._code_fits()
        self.code_resident: set[tuple] = set()  # blocks whose code lines are all in
        self.data_events = self.on["cache.data"] or self.on["misaligned"]
        self.predicts = [s.family == "int" and s.kind in _BRANCHES and
                         self.on["branch.predict"] for s in self.info]
        self._replaying = False
        self._answer: bool | None = None  # the predictor's verdict while replaying

    # ---- the run ------------------------------------------------------------------------
    def run(self, trace: Trace) -> Timeline:
        steps = trace.steps
        timeline = MemoTimeline(self.name, self.opt.cpu)
        timeline.place = self.places.address
        pieces = timeline.pieces
        self._reset_run(trace)
        n, k, clock = len(steps), 0, 0
        state = self._intern(self.pipeline_state())
        live = True  # the model's attributes hold the current state (else only `state`)
        facts = [(d, sorted(d)) for d in (trace.cw_loads, trace.notes)] \
            if trace.cw_loads or trace.notes else []
        stats, memo, lengths = self.stats, self.memo, self.block_length
        while k < n:
            first = steps[k][0]
            stop = min(k + lengths[first], n)
            block = (first, stop - k, steps[stop][0] if stop < n else -1)  # -1: the end
            stats.blocks += 1
            events = None
            fetched = self.fetched_line
            if self._memoizable(block, steps, k, stop):
                events = self._play(steps, k, stop, block, facts)
                entry = memo.get(self._key(block, state, events))
                if entry is not None:
                    stats.hits += 1
                    stats.steps += stop - k
                    stats.hit_steps += stop - k
                    pieces.append((entry, k, clock, [steps[k + j][1][i][0] for j, i in
                                                     entry.sources]))
                    clock += entry.clocks
                    state, live, k = entry.exit, False, stop
                    continue
            if not live:
                self.set_pipeline_state(self.forms[state], clock, k)
            rows: list[tuple] = []
            stop = self._simulate(steps, k, stop, block, rows, events, fetched)
            entry_state, state = state, self._intern(self.pipeline_state())
            if events is not None:
                if events[3] is None:  # the block's first time: its pairs are known now
                    banks = self._banks(steps, k, self._pairs(block, rows, k))
                    events = (*events[:3], banks, events[4])
                entry = _entry(rows, steps, k, clock, self.clock, state)
                if len(memo) < MAX_ENTRIES:
                    memo[self._key(block, entry_state, events)] = entry
                _fill_rows(entry, rows, 0, [steps[k + j][1][i][0] for j, i in entry.sources],
                           self.places.address)
            pieces.append(rows)
            stats.steps += stop - k
            clock, live, k = self.clock, True, stop
        if not live:
            self.set_pipeline_state(self.forms[state], clock, n)
        timeline.end = clock
        return timeline

    def _key(self, block: tuple, state: int, events: tuple) -> tuple:
        """The memo key: the block (first instruction, steps, the next one or -1 at the end),
        the entry state's id and the block's events (see the class docstring)."""
        return block, state, events

    def _intern(self, form: tuple) -> int:
        state = self.states.get(form)
        if state is None:
            state = self.states[form] = len(self.forms)
            self.forms.append(form)
        return state

    def _memoizable(self, block: tuple, steps: list, k: int, stop: int) -> bool:
        """A block that ends a slot, has no instruction whose clocks come from the run's
        data, runs its instructions in order, and on the P54C (first-time pairing) one
        whose instructions all ran before."""
        ok = self.eligible.get(block)
        first, length, successor = block
        if ok is None:
            at_end = successor < 0
            # a slot ends with it: at a control transfer (or the Trace's end), not at the
            # program's last instruction only
            ok = (at_end or self.info[first + length - 1].kind in _BRANCHES) and \
                all(self.info[i].tc.data is None for i in range(first, first + length))
            if ok and self.first_time and not all(i in self.seen for i in
                                                  range(first, first + length)):
                return False  # asked again next time
            self.eligible[block] = ok = list(range(first, first + length)) if ok else False
        # a Trace of the interpreter runs a block's instructions in order, but a Trace
        # can be made otherwise (pentsim.schedule times permuted blocks)
        return bool(ok) and [index for index, _, _ in steps[k:stop]] == ok

    # ---- the events -----------------------------------------------------------------------
    def _play(self, steps: list, k: int, stop: int, block: tuple, facts: list) -> tuple:
        """Play the block's address-dependent events on the real caches and predictor, as
        the model's own issue of the block would (`_memory_waits`, `_fetch`, `predict`),
        and return them (see the class docstring)."""
        on = self.on
        data = self._play_data(steps, k, stop) if self.data_events else ()
        code = self._play_code(block) if on["cache.code"] else ()
        index, _, nxt = steps[stop - 1]
        answer = P55CModel.predict(self, self.info[index], nxt) if self.predicts[index] \
            else None
        pairs = self.pairs.get(block[:2])
        banks = () if not on["imperfect.bank"] else \
            None if pairs is None else self._banks(steps, k, pairs)
        return data, code, answer, banks, \
            tuple(_at(d, keys, k, stop) for d, keys in facts) if facts else ()

    def _play_data(self, steps: list, k: int, stop: int) -> tuple:
        """(access, lines missed, misaligned) of the block's accesses that missed or are
        misaligned, the data cache updated as `_memory_waits` would. An access within the
        most recent line of its set is counted here as the hit it is (one that changes no
        order, as `Cache` plays it); any other goes through the cache."""
        cache_rule = self.on["cache.data"]
        misaligned = MISALIGNED if self.on["misaligned"] else None
        dcache = self.dcache
        sets, nsets = dcache.lines, dcache.sets
        data = []
        position, hits = -1, 0
        for _, these, _ in steps[k:stop]:
            if not these:
                continue
            for address, size, is_write in these:
                position += 1
                missed = 0
                if cache_rule:
                    line = address >> 5
                    ways = sets[line % nsets]
                    if ways and ways[-1] == line and (address + size - 1) >> 5 == line:
                        hits += 1
                    else:
                        missed = dcache.write(address, size) if is_write else \
                            dcache.read(address, size)
                if misaligned is not None and misaligned[size][address & 7]:
                    data.append((position, missed, True))
                elif missed:
                    data.append((position, missed, False))
        dcache.hits += hits
        return tuple(data)

    def _play_code(self, block: tuple) -> tuple[tuple[int, int], ...]:
        """(step, lines missed) of the block's code reads that missed, the code cache
        updated as `_fetch` would; in a code cache that never evicts (`_code_fits`), a
        block whose lines are all in only counts its reads as the hits they are."""
        reads = self._code_reads(block, self.fetched_line)
        self.fetched_line = self.fetch[block[0] + block[1] - 1][2]
        icache = self.icache
        if block in self.code_resident:
            icache.hits += len(reads)
            return ()
        missed = tuple((j, m) for j, address, length in reads
                       if (m := icache.read(address, length)))
        if self.code_fits:  # every line the block reads is now in, and stays in
            self.code_resident.add(block)
        return missed

    def _code_reads(self, block: tuple, fetched: int) -> list[tuple[int, int, int]]:
        """The code-cache reads (step, address, length) of the block entered with code
        line `fetched` fetched last: a step reads unless it lies within the line fetched
        last (`_fetch`)."""
        rest = self.code_reads.get(block)
        first, length, _ = block
        if rest is None:
            rest = self.code_reads[block] = tuple(
                (j, address, size) for j in range(1, length)
                for address, line, last, size in (self.fetch[first + j],)
                if last != self.fetch[first + j - 1][2] or line != last)
        address, line, last, size = self.fetch[first]
        if last != fetched or line != last:
            return [(0, address, size), *rest]
        return list(rest)

    def _code_fits(self) -> bool:
        """No set of the code cache holds more of the program's code lines than it has
        ways: then no line is ever evicted, and a line read once hits for good."""
        per_set: dict[int, set[int]] = {}
        for _, first, last, _ in self.fetch:
            for line in range(first, last + 1):
                per_set.setdefault(line % self.icache.sets, set()).add(line)
        return all(len(lines) <= self.icache.ways for lines in per_set.values())

    def _pairs(self, block: tuple, rows: list, k: int) -> tuple:
        """The block's pairs as (U step, V step), from the rows of its first issue (the
        pairing decisions depend on the instructions alone once all have run)."""
        pairs = tuple((r[5] - k, r[0] - k) for r in rows if r[2] == "V")
        self.pairs[block[:2]] = pairs
        return pairs

    def _banks(self, steps: list, k: int, pairs: tuple) -> tuple[int, ...]:
        """The U steps of the pairs whose halves conflict in a bank (`bank_conflict`)."""
        if not self.on["imperfect.bank"]:
            return ()
        out = []
        for u, v in pairs:
            a = steps[k + u][1]
            if a:
                b = steps[k + v][1]
                if b and bank_conflict(a, b):
                    out.append(u)
        return tuple(out)

    def predict(self, s, nxt: int) -> bool:
        if not self._replaying:
            return super().predict(s, nxt)
        if self._answer is None:
            raise AssertionError(f"memo: the model predicted {s.instr.text}, which the "
                                 "events did not play")
        answer, self._answer = self._answer, None
        return answer

    # ---- a miss -------------------------------------------------------------------------
    def _simulate(self, steps: list, k: int, stop: int, block: tuple, rows: list,
                  events: tuple | None, fetched: int) -> int:
        """Let the model issue the block and return the step after it. With `events`
        (played, the block entered with code line `fetched` fetched last), against
        stand-ins that answer as played, and with each access address marked by its
        position. Without, up to `stop` or the end of the slot that reaches past it (in a
        Trace whose steps leave program order the static block need not end a slot)."""
        if events is None:
            return self.issue_steps(steps, k, stop, rows.append)
        data, code, answer, _, _ = events
        accesses, originals = [], []
        for j in range(k, stop):
            index, these, nxt = steps[j]
            if these:
                originals.append((j, steps[j]))
                tagged = []
                for address, size, is_write in these:
                    tagged.append((_Address(address, len(accesses)), size, is_write))
                    accesses.append((address, size, is_write))
                steps[j] = (index, tuple(tagged), nxt)
        missed = dict(code)
        reads = [(j, address, size, missed.get(j, 0))
                 for j, address, size in self._code_reads(block, fetched)]
        dcache, icache = self.dcache, self.icache
        data_stub = self.dcache = _DataReplay(accesses, {p: m for p, m, _ in data if m})
        code_stub = self.icache = _CodeReplay(reads)
        self.fetched_line = fetched
        self._replaying, self._answer = True, answer
        try:
            end = self.issue_steps(steps, k, stop, rows.append)
        finally:
            self.dcache, self.icache, self._replaying = dcache, icache, False
            for j, step in originals:
                steps[j] = step
        left = [what for what, unmatched in (
            ("data accesses", self.on["cache.data"] and data_stub.next != len(accesses)),
            ("code reads", self.on["cache.code"] and code_stub.next != len(reads)),
            ("the prediction", self._answer is not None),
            ("the block's end", end != stop)) if unmatched]
        if left:
            raise AssertionError(f"memo: the model's issue of steps {k}-{stop - 1} did not "
                                 f"match the events played: {', '.join(left)}")
        return end


def _block_lengths(info: list) -> list[int]:
    """Per instruction: the steps from it through the next control transfer (inclusive)."""
    lengths = [1] * len(info)
    run = 0
    for i in range(len(info) - 1, -1, -1):
        run = 1 if info[i].kind in _BRANCHES else run + 1
        lengths[i] = run
    return lengths


def _at(facts: dict[int, int], steps: list[int], k: int, stop: int) -> tuple:
    """(step - k, value) of the `facts` (a run's data by step, whose steps are `steps`,
    sorted) among steps k..stop-1."""
    i = bisect_left(steps, k)
    out = []
    while i < len(steps) and steps[i] < stop:
        out.append((steps[i] - k, facts[steps[i]]))
        i += 1
    return tuple(out)


# ---- rows -------------------------------------------------------------------------------
def _entry(rows: list, steps: list, k: int, c0: int, c1: int, exit_state: int) -> _Entry:
    """A block's rows (issued from step k at clock c0, ending at c1) as a memo entry:
    relative to k and c0, stall details that name accesses as templates."""
    relative, marked = [], []
    for i, (_, instr, pipe, clock, duration, partner, stalls, unpaired) in enumerate(rows):
        relative.append((instr, pipe, clock - c0, duration, None if partner is None else
                         partner - k, stalls, unpaired))
        if any(_MARK in st.detail for st in stalls):
            marked.append(i)
    if not marked:
        return _Entry(tuple(relative), (), (), c1 - c0, exit_state)
    where = [(j, i) for j in range(len(rows)) for i in range(len(steps[k + j][1]))]
    sources: dict[int, int] = {}  # access position -> index in `sources`
    fixups = tuple((i, tuple(_template(st, where, sources) for st in rows[i][6]))
                   for i in marked)
    return _Entry(tuple(relative), fixups, tuple(where[p] for p in sources), c1 - c0,
                  exit_state)


def _template(stall: Stall, where: list, sources: dict[int, int]) -> Stall | tuple:
    """A stall, or (reason, clocks, parts) when its detail names accesses: the parts
    alternate text and (index in the entry's sources, format spec)."""
    if _MARK not in stall.detail:
        return stall
    parts: list = stall.detail.split(_MARK)
    for i in range(1, len(parts), 2):
        position, spec = parts[i].split(":", 1)
        parts[i] = (sources.setdefault(int(position), len(sources)), spec)
    return (stall.reason, stall.clocks, tuple(parts))


def _filled(template: Stall | tuple, addresses: list[int], place: Callable) -> Stall:
    if isinstance(template, Stall):
        return template
    reason, clocks, parts = template
    return Stall(reason, clocks, "".join(
        part if i % 2 == 0 else
        place(addresses[part[0]]) if part[1] == PLACE else format(addresses[part[0]], part[1])
        for i, part in enumerate(parts)))


def _fill_rows(entry: _Entry, records: list, base: int, addresses: list[int],
               place: Callable) -> None:
    """Write the named accesses' addresses into the rows from `base` whose stalls name
    them (`place`: how a report names an address, `Places.address`)."""
    for row, stalls in entry.fixups:
        r = records[base + row]
        records[base + row] = (*r[:6], tuple(_filled(t, addresses, place) for t in stalls),
                               r[7])


def _replay(entry: _Entry, k: int, c0: int, addresses: list[int], records: list,
            place: Callable) -> None:
    """Append a memo entry's rows for the block issued from step k at clock c0, whose
    named accesses had `addresses`."""
    base = len(records)
    records.extend([(k + i, instr, pipe, c0 + dc, d, None if q is None else k + q, st, u)
                    for i, (instr, pipe, dc, d, q, st, u) in enumerate(entry.rows)])
    if entry.fixups:
        _fill_rows(entry, records, base, addresses, place)


class MemoTimeline(Timeline):
    """A Timeline whose replayed blocks wait as (entry, step, clock, addresses) in
    `pieces`, beside the lists of simulated rows, until something reads `records`: a
    render that wants only the clocks never builds the rows."""

    pieces: list
    place: Callable  # how the report names an address (`Places.address`)

    @property  # type: ignore[override]
    def records(self) -> list[tuple]:
        if self.pieces:
            rows = self._rows
            for piece in self.pieces:
                if type(piece) is list:
                    rows += piece
                else:
                    _replay(*piece, rows, self.place)
            self.pieces = []
        return self._rows

    @records.setter
    def records(self, rows: list[tuple]) -> None:
        self._rows, self.pieces = rows, []
