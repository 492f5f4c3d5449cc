"""Ways to show a Program: the annotated listing, re-assemblable source, and JSON.

`listing()` is what `pentsim parse` prints: address, bytes, size and the normalised
instruction beside the source line it came from. `to_source()` writes the program back as one
self-contained MASM file (INCLUDEs expanded, aliases and implied operands made explicit)
that assembles to the same bytes; the round-trip test relies on it.
"""

from __future__ import annotations

import re
from pathlib import Path

from pentsim.masm.program import Program, masm_number


def listing(program: Program, only: str | None = None) -> str:
    """The annotated listing: one line per data item and instruction, in address order.

    With `only` (a file path), just the lines that came from that file: how a fragment such
    as a Z-buffer section looks inside the program that INCLUDEs it.
    """
    rows: list[tuple[int, int, str]] = []  # (address, order, text)
    mine = (lambda loc: Path(loc.path).resolve() == Path(only).resolve()) if only else \
        (lambda loc: True)
    if only is None:
        for seg in program.segments:
            kind = "code" if seg.is_code else "data"
            rows.append((seg.base, 0, f"; segment {seg.name} ({kind}) at {seg.base:08X}, "
                                      f"{len(seg.data)} bytes"))
    labels = {s.value: s.name for s in program.symbols.values()
              if s.kind == "code" and s.loc is not None and mine(s.loc)}
    for d in program.data_items:
        if not mine(d.loc):
            continue
        shown = d.data[:8].hex(" ") + (" …" if len(d.data) > 8 else "")
        name = d.name or ""
        rows.append((d.address, 1, f"{d.address:08X}  {shown:<26} {len(d.data):>5}  "
                                   f"{name} {d.kind.upper()}   ; {_where(d.loc)}"))
    for i in program.instructions:
        if not mine(i.loc):
            continue
        if i.address in labels:
            rows.append((i.address, 1, f"{'':8}  {'':26} {'':5}  {labels[i.address]}:"))
        rows.append((i.address, 2, f"{i.address:08X}  {i.encoding.hex(' '):<26} "
                                   f"{i.length:>5}    {i.text:<40} ; {_where(i.loc)}  "
                                   f"{i.loc.text.strip()}"))
    rows.sort(key=lambda r: (r[0], r[1]))
    if only is None:
        header = f"; {program.path}: {len(program.instructions)} instructions, " \
                 f"{sum(len(s.data) for s in program.segments)} bytes"
    else:
        header = f"; {only}: a fragment, laid out as {program.path} INCLUDEs it"
    return "\n".join([header] + [r[2] for r in rows]) + "\n"


def includers(fragment: str | Path, _seen: tuple[Path, ...] = ()) -> list[Path]:
    """The .asm files below the fragment's folder (and its parent) that INCLUDE it, directly
    or through other fragments: the INCLUDE must name this very file (relative to the
    including file), not another file of the same name in another folder."""
    path = Path(fragment)
    target = path.resolve()
    found: list[Path] = []
    for candidate in _including(path, target, "*.asm"):
        if candidate not in found:
            found.append(candidate)
    if not found:
        for inc in _including(path, target, "*.inc"):
            if inc.resolve() not in _seen:
                found += [f for f in includers(inc, (*_seen, target)) if f not in found]
    return found


def _including(path: Path, target: Path, glob: str) -> list[Path]:
    """The files matching `glob` below the fragment's folder and its parent whose INCLUDE
    lines name `target`."""
    pattern = re.compile(rf"^\s*INCLUDE\s+(\S*[/\\])?{re.escape(path.name)}\s*(;.*)?$",
                         re.IGNORECASE | re.MULTILINE)
    out = []
    for folder in dict.fromkeys((path.parent, path.parent.parent)):
        for candidate in sorted(folder.rglob(glob)):
            try:
                text = candidate.read_text(encoding="latin-1")
            except OSError:
                continue
            names = (m.group(0).split(None, 1)[1].split(";")[0].strip()
                     for m in pattern.finditer(text))
            if any((candidate.parent / n.replace("\\", "/")).resolve() == target
                   for n in names) and candidate not in out:
                out.append(candidate)
    return out


def _where(loc) -> str:
    return f"{loc.path.rsplit('/', 1)[-1]}:{loc.line}"


_DIRECTIVE_FOR_UNIT = {1: "DB", 2: "DW", 4: "DD", 6: "DF", 8: "DQ", 10: "DT"}
_TYPE_FOR_UNIT = {1: "BYTE", 2: "WORD", 4: "DWORD", 6: "FWORD", 8: "QWORD", 10: "TBYTE"}


def to_source(program: Program) -> str:
    """The program as one MASM file that assembles to the same segments, bytes and symbols.

    Data keeps its element size (REAL4 becomes DD of the same bits), procedures their
    PROC/ENDP, and region markers are re-emitted where an instruction's regions change.
    An instruction decoded from data in a code segment is written as its bytes (a DB, with
    the instruction as a comment), so it decodes the same again.
    """
    out = [".586", ".MMX", ".MODEL FLAT"]
    labels: dict[int, list[str]] = {}
    units = {}
    for s in program.symbols.values():
        if s.kind == "code" and s.name not in program.procs:
            labels.setdefault(s.value, []).append(s.name)
        if s.kind == "data":
            units[s.value, s.name] = s.size
    starts = {p.start: p.name for p in program.procs.values()}
    ends: dict[int, list[str]] = {}
    for p in program.procs.values():
        ends.setdefault(p.end, []).append(p.name)
    for seg in program.segments:
        out.append(f"{seg.name} SEGMENT")
        address, regions = seg.base, ()
        items = sorted(
            [(d.address, 0, d) for d in program.data_items if seg.base <= d.address < seg.end]
            + [(i.address, 1, i) for i in program.instructions
               if seg.base <= i.address < seg.end], key=lambda t: (t[0], t[1]))
        for at, kind, item in items:
            if at > address:
                out.append(f"    DB {at - address} DUP(0)")
            if kind == 0 and seg.is_code:
                # data in code runs as the instructions decoded from it (emitted below as
                # their bytes); a name on it stays a data label of its unit
                if item.name:
                    unit = units.get((at, item.name), 1)
                    out.append(f"{item.name} LABEL {_TYPE_FOR_UNIT.get(unit, 'BYTE')}")
                continue
            if kind == 0:
                unit = units.get((at, item.name), 1) if item.name else 1
                if len(item.data) % unit:
                    unit = 1
                values = [int.from_bytes(item.data[k:k + unit], "little")
                          for k in range(0, len(item.data), unit)]
                out.append(f"{item.name or ''} {_DIRECTIVE_FOR_UNIT[unit]} "
                           + ", ".join(masm_number(v) for v in values))
                address = at + len(item.data)
                continue
            out += [f"{name} ENDP" for name in ends.get(at, [])]
            if item.regions != regions:
                out += ["; PMMX-END"] * len(regions) + \
                    [f"; PMMX-BEGIN {r}" for r in item.regions]
                regions = item.regions
            if at in starts:
                out.append(f"{starts[at]} PROC")
            out += [f"{name}:" for name in labels.get(at, [])]
            if item.from_data:
                out.append(f"    DB {', '.join(f'{b:03X}h' for b in item.encoding)}"
                           f"    ; {item.text}")
            else:
                out.append(f"    {item.text}")
            address = item.next_address
        out += ["; PMMX-END"] * len(regions)
        out += [f"{name} ENDP" for name in ends.get(address, [])]
        if seg.end > address:
            out.append(f"    DB {seg.end - address} DUP(0)")
        out.append(f"{seg.name} ENDS")
    out.append(f"END {program.entry}" if program.entry else "END")
    return "\n".join(out) + "\n"


def to_json(program: Program) -> dict:
    """The program as plain data (for `pentsim parse --json`)."""
    return {
        "path": program.path,
        "entry": program.entry,
        "files": program.files,
        "segments": [{"name": s.name, "base": s.base, "size": len(s.data), "code": s.is_code}
                     for s in program.segments],
        "symbols": {name: {"kind": s.kind, "value": s.value, "size": s.size}
                    for name, s in program.symbols.items()},
        "procs": {name: {"start": p.start, "end": p.end} for name, p in program.procs.items()},
        "data": [{"address": d.address, "name": d.name, "kind": d.kind, "bytes": d.data.hex(),
                  "file": d.loc.path, "line": d.loc.line} for d in program.data_items],
        "instructions": [
            {"address": i.address, "bytes": i.encoding.hex(), "size": i.length,
             "mnemonic": i.mnemonic, "text": i.text, "file": i.loc.path, "line": i.loc.line,
             "source": i.loc.text.strip(), "proc": i.proc, "regions": list(i.regions)}
            for i in program.instructions
        ],
    }
