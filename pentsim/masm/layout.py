"""Statements to a Program: INCLUDEs, segments, symbols, data bytes, addresses, encodings.

Layout runs in passes, the way a two-pass assembler does, plus branch relaxation:
1. expand INCLUDEs and walk the statements once, assigning each to a segment and defining
   every label, variable and equate (so forward references work);
2. place the segments one after another from `BASE` (each on a 4 KiB page) and give every
   item an address, with each instruction at its current length estimate;
3. encode every instruction at its address; if any length changed, place and encode again
   (jumps start short and grow only when their target is out of reach);
4. emit the data bytes, which may refer to any address.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from pentsim.isa import mnemonics, registers
from pentsim.masm import ast
from pentsim.masm.decode import MAX_LENGTH, Decoded, decode
from pentsim.masm.encode import encode
from pentsim.masm.errors import MasmError, SourceLoc, did_you_mean
from pentsim.masm.operands import (
    PTR_SIZES,
    Scope,
    constant,
    evaluate,
    expand_implied,
    int_bytes,
    prefix_for,
    real_bytes,
    to_operand,
)
from pentsim.masm.parser import parse_file, parse_text
from pentsim.masm.program import (
    DataItem,
    Imm,
    Instr,
    Mem,
    Operand,
    Proc,
    Program,
    SegmentImage,
    Symbol,
    Target,
)
from pentsim.masm.source import examine, shown_name

BASE = 0x00400000
PAGE = 0x1000
DATA_SIZES = {"db": 1, "sbyte": 1, "byte": 1, "dw": 2, "sword": 2, "word": 2, "dd": 4,
              "sdword": 4, "dword": 4, "real4": 4, "df": 6, "fword": 6, "dq": 8, "qword": 8,
              "real8": 8, "dt": 10, "tbyte": 10, "real10": 10}
_BRANCHES = {f"j{cc}" for cc in mnemonics.CONDITIONS} | {"jmp", "call", "loop", "loope",
                                                          "loopne", "jecxz"}
_MAX_PASSES = 16
MAX_IMAGE = 64 << 20  # bytes: a listing that lays out larger than this is surely a typo


def assemble(path: str | Path) -> Program:
    """Parse and lay out the listing at `path`, following its INCLUDEs."""
    files: list[str] = []
    warnings: list[str] = []
    statements = _expand(Path(path), files, (), warnings)
    return _Layout(str(path), statements, files, warnings).run()


def assemble_text(text: str, path: str = "<string>") -> Program:
    """Lay out a listing given as text; INCLUDEs are relative to `path`'s directory."""
    files = [path]
    warnings: list[str] = []
    statements = _follow(parse_text(text, path, warnings), Path(path), files, (), warnings)
    return _Layout(path, statements, files, warnings).run()


def _expand(path: Path, files: list[str], stack: tuple[Path, ...], warnings: list[str],
            loc: SourceLoc | None = None) -> list[ast.Statement]:
    resolved, kind = examine(path, loc)
    if resolved in stack:
        raise MasmError(f"{path} INCLUDEs itself", loc)
    if kind == "directory":
        raise MasmError(f"{path} is a directory, not a listing", loc,
                        "INCLUDE names a file" if loc else "give the .asm file inside it")
    if kind == "missing":
        raise MasmError(f"cannot find {shown_name(path)}", loc, "INCLUDE paths are relative "
                        "to the file that includes them" if loc else "")
    files.append(str(path))
    return _follow(parse_file(path, warnings), path, files, (*stack, resolved), warnings)


def _follow(statements: list[ast.Statement], path: Path, files: list[str],
            stack: tuple[Path, ...], warnings: list[str]) -> list[ast.Statement]:
    out: list[ast.Statement] = []
    for st in statements:
        if isinstance(st, ast.Include):
            out.extend(_expand(path.parent / st.filename, files, stack, warnings, st.loc))
        else:
            out.append(st)
    return out


# an equate's definition: (statement position, the statement, the item that places its `$`)
_EquateDef = tuple[int, ast.Assign, "_Item | None"]


class _Unresolved(Exception):  # noqa: N818 - control flow inside _equate_value
    """An equate's expression names an equate whose value is not known yet."""

    def __init__(self, needed: _EquateDef, name: str, loc: SourceLoc):
        super().__init__(name)
        self.needed, self.name, self.loc = needed, name, loc


@dataclass
class _Seg:
    name: str
    items: list = field(default_factory=list)  # (statement, size estimate) in order
    is_code: bool = False
    base: int = 0
    size: int = 0


@dataclass
class _Item:
    """One statement placed in a segment, with its address and size in the current pass."""

    statement: ast.Statement
    segment: _Seg
    position: int  # index in the statement list, for `=` redefinitions
    address: int = 0
    size: int = 0
    encoding: bytes = b""
    operands: tuple = ()
    mnemonic: str = ""
    proc: str | None = None
    regions: tuple[str, ...] = ()
    prefix: str | None = None  # 'rep', 'repe', 'repne' or 'lock'


class _Layout:
    def __init__(self, path: str, statements: list[ast.Statement], files: list[str],
                 warnings: list[str]):
        self.path = path
        self.statements = statements
        self.files = files
        self.warnings = warnings
        self.segments: dict[str, _Seg] = {}
        self.items: list[_Item] = []
        self.labels: dict[str, _Item] = {}  # lower-case name -> defining item
        self.label_names: dict[str, str] = {}
        # name -> its definitions in order: (position, statement, item placing `$`)
        self.equates: dict[str, list[_EquateDef]] = {}
        self._values: dict[tuple[str, int], int] | None = None  # equates, while addresses hold
        self.externs: dict[str, SourceLoc] = {}
        self.procs: dict[str, tuple[_Item, _Item | None]] = {}
        self.entry: str | None = None

    # ---- pass 1: segments, names --------------------------------------------------------
    def run(self) -> Program:
        self._collect()
        self._place_and_encode()
        return self._program()

    def _collect(self) -> None:
        current: _Seg | None = None
        open_procs: list[tuple[str, _Item]] = []
        regions: list[str] = []
        for position, st in enumerate(self.statements):
            match st:
                case ast.DotDirective(".data" | ".data?" | ".const" as name):
                    # MASM's simplified segments: .DATA is _DATA, .DATA? _BSS, .CONST CONST
                    current = self._segment({".data": "_DATA", ".data?": "_BSS",
                                             ".const": "CONST"}[name])
                case ast.DotDirective(".code"):
                    current = self._segment("_TEXT")
                case ast.DotDirective():
                    pass  # .586, .MMX, .MODEL: the simulated CPU is fixed
                case ast.Segment(name):
                    current = self._segment(name)
                case ast.Ends(name):
                    if current is None or current.name.lower() != name.lower():
                        raise MasmError(f"{name} ENDS without a matching SEGMENT", st.loc)
                    current = None
                case ast.Assign():
                    here = None
                    if current is not None:  # a zero-size item, so `$` has a value
                        here = _Item(st, current, position)
                        self.items.append(here)
                        current.items.append(here)
                    self._define_equate(position, st, here)
                case ast.Public():
                    pass  # every symbol is visible to the runner anyway
                case ast.Extern(names):
                    for name, _ in names:
                        self.externs[name.lower()] = st.loc
                case ast.End(entry):
                    self.entry = entry
                    break
                case ast.RegionBegin(name):
                    regions.append(name)
                case ast.RegionEnd():
                    if not regions:
                        raise MasmError("PMMX-END without a PMMX-BEGIN", st.loc)
                    regions.pop()
                case _:
                    if current is None:
                        raise MasmError("this must be inside a segment", _loc(st),
                                        "put .DATA or .CODE (or NAME SEGMENT) before it")
                    item = _Item(st, current, position, regions=tuple(regions),
                                 proc=open_procs[-1][0] if open_procs else None)
                    self._add(item, open_procs)
        if open_procs:
            name, item = open_procs[-1]
            raise MasmError(f"PROC {name} has no ENDP", _loc(item.statement))

    def _add(self, item: _Item, open_procs: list[tuple[str, _Item]]) -> None:
        st = item.statement
        if isinstance(st, ast.Proc):
            self._define_label(st.name, item, st.loc)
            open_procs.append((st.name, item))
        elif isinstance(st, ast.Endp):
            if not open_procs or open_procs[-1][0].lower() != st.name.lower():
                raise MasmError(f"{st.name} ENDP does not close an open PROC", st.loc)
            name, start = open_procs.pop()
            self.procs[name.lower()] = (start, item)
        elif isinstance(st, ast.Label | ast.LabelDirective):
            self._define_label(st.name, item, st.loc)
        elif isinstance(st, ast.DataDef) and st.name:
            self._define_label(st.name, item, st.loc)
        elif isinstance(st, ast.Instruction):
            item.segment.is_code = True
            self._check_mnemonic(st)
        self.items.append(item)
        item.segment.items.append(item)

    def _segment(self, name: str) -> _Seg:
        return self.segments.setdefault(name.lower(), _Seg(name))

    def _define_label(self, name: str, item: _Item, loc: SourceLoc) -> None:
        key = name.lower()
        if mnemonics.canonical(key) is not None or registers.lookup(key) is not None:
            raise MasmError(f"{name} is a reserved word and cannot be a label", loc,
                            "MASM reserves instruction and register names")
        if key in self.labels or key in self.equates:
            prev = self.labels.get(key)
            where = f" (first defined at {_loc(prev.statement)})" if prev else ""
            raise MasmError(f"{name} is defined twice{where}", loc)
        self.labels[key] = item
        self.label_names[key] = name

    def _define_equate(self, position: int, st: ast.Assign, here: _Item | None) -> None:
        key = st.name.lower()
        if key in self.labels:
            raise MasmError(f"{st.name} is already a label", st.loc)
        previous = self.equates.setdefault(key, [])
        if previous and (st.fixed or previous[-1][1].fixed):
            raise MasmError(f"{st.name} EQU cannot be redefined", st.loc)
        previous.append((position, st, here))

    def _check_mnemonic(self, st: ast.Instruction) -> None:
        reason = mnemonics.UNSUPPORTED.get(st.mnemonic)
        if reason is not None:
            raise MasmError(f"{st.mnemonic.upper()} is not supported in flat user code: "
                            f"{reason}", st.loc)
        if mnemonics.canonical(st.mnemonic) is None:
            hint = did_you_mean(st.mnemonic, mnemonics.ALL_SPELLINGS)
            if not st.operands:
                hint = (hint + " " if hint else "") + "(a label needs a colon: NAME:)"
            raise MasmError(f"unknown mnemonic {st.mnemonic.upper()}", st.loc, hint)

    # ---- names ------------------------------------------------------------------------
    def _scope(self, item: _Item | None, here: int, position: int) -> Scope:
        def lookup(name: str, loc: SourceLoc) -> Symbol | int:
            return self._lookup(name, loc, position)

        return Scope(lookup, here)

    def _lookup(self, name: str, loc: SourceLoc, position: int) -> Symbol | int:
        key = name.lower()
        if key in self.labels:
            return self._symbol(key)
        if key in self.equates:
            return self._equate_value(self._equate_at(key, position))
        if key in self.externs:
            return Symbol(name, "extern", 0, loc=self.externs[key])
        names = list(self.label_names.values()) + [d[0][1].name for d in self.equates.values()]
        raise MasmError(f"undefined symbol {name}", loc, did_you_mean(name, names))

    def _equate_at(self, key: str, position: int) -> _EquateDef:
        """The definition of equate `key` that a statement at `position` sees: the last one
        before it (`=` may be redefined), or the first for a forward reference."""
        defs = self.equates[key]
        return next((d for d in reversed(defs) if d[0] < position), defs[0])

    def _equate_value(self, wanted: _EquateDef) -> int:
        """The value of one equate definition, resolved with a worklist, not recursion.

        An equate may name other equates, forward or backward, in chains hundreds long
        (`A1 = A0 + 1` …). Evaluating one whose operands are not known yet stops at the
        first unknown (`_Unresolved`); that one is resolved first, then the first again.
        Values are kept in `self._values` while the addresses stand still (they may use
        labels and `$`), else only for this one lookup."""
        values = self._values if self._values is not None else {}
        pending = [wanted]
        while pending:
            position, st, item = pending[-1]
            if (st.name.lower(), position) in values:
                pending.pop()
                continue

            def lookup(name: str, loc: SourceLoc, at: int = position) -> Symbol | int:
                key = name.lower()
                if key not in self.equates:
                    return self._lookup(name, loc, at)
                needed = self._equate_at(key, at)
                known = values.get((key, needed[0]))
                if known is None:
                    raise _Unresolved(needed, name, loc)
                return known

            try:
                scope = Scope(lookup, item.address if item is not None else 0)
                values[(st.name.lower(), position)] = constant(st.expr, scope, st.loc,
                                                               f"value of {st.name}")
            except _Unresolved as e:
                if e.needed in pending:
                    raise MasmError(f"{e.name} is defined in terms of itself", e.loc) from None
                pending.append(e.needed)
        return values[(wanted[1].name.lower(), wanted[0])]

    def _symbol(self, key: str) -> Symbol:
        item = self.labels[key]
        st = item.statement
        name = self.label_names[key]
        if isinstance(st, ast.DataDef):
            return Symbol(name, "data", item.address, DATA_SIZES[st.kind], item.size,
                          item.segment.name, st.loc)
        if isinstance(st, ast.LabelDirective) and st.type in PTR_SIZES:
            return Symbol(name, "data", item.address, PTR_SIZES[st.type], 0,
                          item.segment.name, st.loc)
        return Symbol(name, "code", item.address, 0, 0, item.segment.name, _loc(st))

    # ---- passes 2 and 3: addresses and encodings --------------------------------------
    def _place_and_encode(self) -> None:
        for item in self.items:
            item.size = self._size_estimate(item)
        for _ in range(_MAX_PASSES):
            self._values = None  # addresses move while placing
            self._place()
            self._values = {}  # and stand still until the next placement
            changed = False
            for item in self.items:
                if isinstance(item.statement, ast.Instruction):
                    self._encode(item)
                    changed |= len(item.encoding) != item.size
                    item.size = len(item.encoding)
            if not changed:
                return
        raise MasmError("instruction lengths do not settle (a jump at the limit of its range?)")

    def _place(self) -> None:
        address = BASE
        for seg in self.segments.values():
            seg.base = address
            for item in seg.items:
                if isinstance(item.statement, ast.Align):
                    n = constant(item.statement.expr, self._scope(item, address, item.position),
                                 item.statement.loc, "alignment")
                    if n <= 0 or n & (n - 1):
                        raise MasmError(f"ALIGN {n} is not a power of two", item.statement.loc)
                    item.size = -address % n
                item.address = address
                address += item.size
                if address - BASE > MAX_IMAGE:
                    raise MasmError(f"the program grows past {MAX_IMAGE >> 20} MiB here",
                                    _loc(item.statement), "is a DUP count or ALIGN too large?")
            seg.size = address - seg.base
            address = (address + PAGE - 1) // PAGE * PAGE + (PAGE if seg.size == 0 else 0)

    def _size_estimate(self, item: _Item) -> int:
        st = item.statement
        if isinstance(st, ast.DataDef):
            return self._data_size(st, item)
        if isinstance(st, ast.Instruction):
            return 2
        return 0

    def _encode(self, item: _Item) -> None:
        st = item.statement
        mnemonic = mnemonics.canonical(st.mnemonic)
        scope = self._scope(item, item.address, item.position)
        branch = mnemonic in _BRANCHES
        ops = [to_operand(evaluate(e, scope, st.loc), st.loc, branch) for e in st.operands]
        mnemonic, ops = expand_implied(mnemonic, ops, st.loc)
        ops = _fit_immediates(mnemonic, ops, st.loc)
        item.prefix = prefix_for(st.prefix, mnemonic, ops, st.loc)
        item.encoding, item.operands = encode(mnemonic, tuple(ops), item.address, st.loc,
                                              item.prefix)
        item.mnemonic = mnemonic

    # ---- data -------------------------------------------------------------------------
    def _data_size(self, st: ast.DataDef, item: _Item) -> int:
        unit = DATA_SIZES[st.kind]
        scope = self._scope(item, 0, item.position)
        return sum(self._item_count(x, unit, scope, st.loc) for x in st.items) * unit

    def _item_count(self, x, unit: int, scope: Scope, loc: SourceLoc) -> int:
        if isinstance(x, ast.Dup):
            count = constant(x.count, scope, loc, "DUP count")
            if count < 0:
                raise MasmError(f"DUP count {count} is negative", loc)
            return count * sum(self._item_count(i, unit, scope, loc) for i in x.items)
        if isinstance(x, ast.Str) and unit == 1:
            return max(1, len(x.text))
        return 1

    def _data_bytes(self, item: _Item) -> bytes:
        st = item.statement
        unit = DATA_SIZES[st.kind]
        scope = self._scope(item, item.address, item.position)
        out = bytearray()
        for x in st.items:
            out += self._item_bytes(x, unit, scope, st.loc, st.kind)
        return bytes(out)

    def _item_bytes(self, x, unit: int, scope: Scope, loc: SourceLoc, kind: str) -> bytes:
        if isinstance(x, ast.Dup):
            count = constant(x.count, scope, loc, "DUP count")
            once = b"".join(self._item_bytes(i, unit, scope, loc, kind) for i in x.items)
            return once * count
        if isinstance(x, ast.Undefined):
            return bytes(unit)
        if isinstance(x, ast.Str) and unit == 1:
            return x.text.encode("latin-1") or b"\0"
        real = _real_text(x)
        if real is not None:
            return real_bytes(real, unit, loc)
        if kind.startswith("real"):
            return real_bytes(str(constant(x, scope, loc)), unit, loc)
        lin = evaluate(x, scope, loc)
        if lin.regs or lin.register_only is not None:
            raise MasmError("a data initialiser cannot use registers", loc)
        return int_bytes(lin.const, unit, loc)

    # ---- the Program --------------------------------------------------------------------
    def _program(self) -> Program:
        images = {key: SegmentImage(seg.name, seg.base, bytearray(seg.size), seg.is_code)
                  for key, seg in self.segments.items()}
        data_items: list[DataItem] = []
        for item in self.items:
            image = images[item.segment.name.lower()]
            offset = item.address - image.base
            st = item.statement
            if isinstance(st, ast.Instruction):
                image.data[offset:offset + len(item.encoding)] = item.encoding
            elif isinstance(st, ast.DataDef):
                data = self._data_bytes(item)
                image.data[offset:offset + len(data)] = data
                data_items.append(DataItem(item.address, st.name, st.kind, data, st.loc))
            elif isinstance(st, ast.Align) and image.is_code:
                image.data[offset:offset + item.size] = b"\x90" * item.size
        instructions: list[Instr] = []
        for key, seg in self.segments.items():
            if seg.is_code:
                instructions += self._code(seg, images[key], len(instructions))
        symbols = {self.label_names[k]: self._symbol(k) for k in self.labels}
        for key, defs in self.equates.items():
            st = defs[-1][1]
            symbols[st.name] = Symbol(st.name, "equate", self._lookup(key, st.loc, 1 << 30))
        procs = {}
        for start, end in self.procs.values():
            name = start.statement.name
            procs[name] = Proc(name, start.address, end.address, start.statement.loc)
        entry = self.entry
        if entry is not None and entry.lower() not in self.labels:
            raise MasmError(f"END names {entry}, which is not defined", None)
        return Program(self.path, instructions, list(images.values()), symbols, procs,
                       data_items, entry, self.files, self.warnings)


    # ---- code: assembled instructions, and the bytes between them decoded ----------------
    def _code(self, seg: _Seg, image: SegmentImage, first: int) -> list[Instr]:
        """The instructions of one code segment, in address order, covering every byte.

        Data (DB, DW, …) and ALIGN padding in code are decoded (`masm/decode.py`) and run
        like any instruction. Decoding may run on into the next statement's bytes (`DB 66h`
        before `mov eax, ebx` is one instruction, `mov ax, bx`); an assembled instruction
        taken in whole that way is replaced by the decoded one. A label inside a decoded
        instruction, or a decoded instruction that ends inside an assembled one, is an error.
        """
        out: list[Instr] = []
        labels = {item.address: self.label_names[key] for key, item in self.labels.items()
                  if item.segment is seg}
        # the instruction that a window of bytes begins with, where no operand depends on
        # the address (a branch target does): data in code repeats (a DUP of zeros is
        # thousands of ADD [EAX], AL), and each window is decoded once
        decoded: dict[bytes, Decoded] = {}
        pos = seg.base
        for item in seg.items:
            st = item.statement
            if not isinstance(st, ast.Instruction | ast.DataDef | ast.Align) or not item.size:
                continue
            end = item.address + item.size
            if end <= pos:
                continue  # taken in whole by a decoded instruction before it
            if isinstance(st, ast.Instruction):
                if item.address < pos:
                    raise MasmError(f"the bytes before this instruction decode into one that "
                                    f"ends inside it (at {pos:#010x})", st.loc,
                                    "a DB of prefixes or opcodes must make whole instructions")
                out.append(Instr(
                    first + len(out), item.address, item.mnemonic, st.mnemonic,
                    item.operands, item.encoding, st.loc,
                    _text(item.mnemonic, item.operands, item.prefix), item.proc, item.regions,
                    rep=item.prefix if item.prefix != "lock" else None,
                    lock=item.prefix == "lock",
                ))
                pos = end
                continue
            at = max(pos, item.address)
            while at < end:
                window = bytes(image.data[at - image.base:at - image.base + MAX_LENGTH])
                d = decoded.get(window)
                if d is None:
                    d = decode(window, at, st.loc, labels)
                    if not any(isinstance(op, Target) for op in d.operands):
                        decoded[window] = d
                after = at + d.length
                inside = [name for address, name in labels.items() if at < address < after]
                if inside:
                    raise MasmError(f"label {inside[0]} is inside the instruction decoded from "
                                    f"the bytes at {at:#010x}", st.loc,
                                    "a jump there would run other bytes than the ones at it")
                prefix = d.rep or ("lock" if d.lock else None)
                out.append(Instr(
                    first + len(out), at, d.mnemonic, d.mnemonic, d.operands,
                    bytes(image.data[at - image.base:after - image.base]), st.loc,
                    _text(d.mnemonic, d.operands, prefix), item.proc, item.regions,
                    rep=d.rep, lock=d.lock, from_data=True,
                ))
                at = after
            pos = at
        return out


def _real_text(x) -> str | None:
    """The text of a real literal, with its sign ('-2.5' from UnOp('-', Real('2.5')))."""
    if isinstance(x, ast.Real):
        return x.text
    if isinstance(x, ast.UnOp) and x.op in "+-" and isinstance(x.operand, ast.Real):
        return ("-" if x.op == "-" else "") + x.operand.text
    return None


def _fit_immediates(mnemonic: str, ops: list[Operand], loc: SourceLoc) -> list[Operand]:
    """Immediates of byte and word instructions, reduced the way MASM reduces them.

    MASM evaluates constants in 32 bits, then accepts for an n-bit operand (n = 8 or 16) a
    value whose bits above n are all zeros or all ones, and keeps its low n bits: so
    `AND DH, NOT 80H` (NOT 80H is 0FFFFFF7Fh) is `AND DH, 7FH`, as MASM 5.1/6.1 and TASM
    assemble it, and -200 for a byte is 38h. In numbers, the value lies in [-2**n, 2**n).
    Anything else is a real overflow and an error (256, or -257, for a byte), before the
    encoder would say only "invalid operands".
    """
    sized = [o for o in ops if not isinstance(o, Imm)]
    width = max((o.reg.size for o in sized if hasattr(o, "reg") and o.reg.kind == "gpr"),
                default=0) or max((o.size for o in sized if isinstance(o, Mem)), default=0)
    if width not in (1, 2) or mnemonic in _SHIFTS:
        return ops
    bits = 8 * width
    out = []
    for o in ops:
        if isinstance(o, Imm) and not -(1 << (bits - 1)) <= o.value < (1 << bits):
            if not -(1 << bits) <= _signed32(o.value) < (1 << bits):
                raise MasmError(f"immediate {o.value} does not fit in {bits} bits", loc)
            o = Imm(o.value & ((1 << bits) - 1))
        out.append(o)
    return out


def _signed32(value: int) -> int:
    """A constant as MASM holds it: a 32-bit two's-complement number."""
    value &= 0xFFFFFFFF
    return value - (1 << 32) if value >> 31 else value


_SHIFTS = {"shl", "shr", "sar", "rol", "ror", "rcl", "rcr", "shld", "shrd", "ret"}


def _text(mnemonic: str, ops: tuple[Operand, ...], prefix: str | None = None) -> str:
    """The instruction as MASM text; a string instruction's operands (and XLAT's) are
    implied by its mnemonic, so they are not shown (`rep movsd`)."""
    shown = () if mnemonic in mnemonics.STRING or mnemonic == "xlat" else ops
    head = f"{prefix} {mnemonic}" if prefix else mnemonic
    return f"{head} {', '.join(_fmt(o) for o in shown)}".rstrip()


def _fmt(op: Operand) -> str:
    return str(op)


def _loc(st: ast.Statement) -> SourceLoc:
    return st.loc
