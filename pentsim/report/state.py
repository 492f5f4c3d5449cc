"""What `pentsim run` prints: the registers and data symbols a call left behind.

Registers the call changed are marked (see `Run.changed`: ST(i) by its tag and value, not
by the stale bits of an empty register). The x87 line gives TOP and which of ST(0) … ST(7)
hold values, so an MMX routine that ends with EMMS reads as what it is: every register
empty again, TOP 0.
"""

from __future__ import annotations

from pentsim.exec.run import Run, st_tags
from pentsim.exec.state import TAG_EMPTY
from pentsim.isa import f80, registers

_FLAG_BITS = (("CF", 1), ("PF", 4), ("AF", 16), ("ZF", 64), ("SF", 128), ("DF", 1024),
              ("OF", 2048))


def state_json(result: Run) -> dict:
    """Registers as hex strings, memory by symbol as hex bytes, steps and warnings."""
    width = {"eflags": 8, "fpu_cw": 4, "fpu_sw": 4, "fpu_tags": 4}
    shown = {}
    for name, value in result.regs.items():
        digits = 16 if name.startswith("mm") else 20 if name.startswith("st") else \
            width.get(name, 8)
        shown[name] = f"0x{value:0{digits}x}"
    memory = {d.name: result.memory(d.name).hex(" ")
              for d in result.program.data_items if d.name}
    return {"regs": shown, "memory": memory, "steps": result.steps,
            "warnings": result.warnings}


def state_text(result: Run) -> str:
    """The registers (changed ones marked with *) and every data symbol's bytes."""
    regs, changed = result.regs, result.changed()
    tags = st_tags(regs)
    lines = [f"{result.program.path}: {result.steps} instructions executed; the entry "
             "returned", "registers (* = changed by the run):"]

    def cell(name: str, text: str) -> str:
        return f"{'*' if name in changed else ' '} {name:<6} {text}"

    lines += ["  ".join(cell(n, f"{regs[n]:08x}") for n in registers.GPR32[i:i + 4])
              for i in (0, 4)]
    lines += ["  ".join(cell(f"mm{i}", f"{regs[f'mm{i}']:016x}") for i in range(j, j + 4))
              for j in (0, 4)]
    for j in range(8):
        value = "empty" if tags[j] == TAG_EMPTY else \
            f"{regs[f'st{j}']:020x}  {f80.to_float(regs[f'st{j}'])!r}"
        lines.append(cell(f"st{j}", value))
    flags = regs["eflags"]
    names = " ".join(n for n, bit in _FLAG_BITS if flags & bit)
    lines.append(cell("eflags", f"{flags:08x} [{names}]"))
    top = (regs["fpu_sw"] >> 11) & 7
    held = [f"st{j}" for j in range(8) if tags[j] != TAG_EMPTY]
    stack = f"TOP {top}, " + (f"{len(held)} of 8 hold values" if held else "all empty")
    lines.append(cell("fpu_cw", f"{regs['fpu_cw']:04x}") + "  " +
                 cell("fpu_sw", f"{regs['fpu_sw']:04x}") + "  " +
                 cell("fpu_tags", f"{regs['fpu_tags']:04x}") + f"  (x87 stack: {stack})")
    lines.append("memory:")
    for d in result.program.data_items:
        if not d.name:
            continue
        data = result.memory(d.name)
        for k in range(0, max(len(data), 1), 16):
            label = f"{d.name} ({d.kind.upper()}, {len(data)} bytes)" if k == 0 else ""
            lines.append(f"  {d.address + k:08X}  {data[k:k + 16].hex(' '):<47}  {label}")
    return "\n".join(lines) + "\n"
