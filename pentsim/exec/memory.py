"""Flat 32-bit memory made of named regions; any access outside them is a fault.

A program's segments, the stack and the buffers a harness adds are each a `Region`. Reads
and writes check that the whole access lies inside one region, so a kernel that runs off the
end of `turbulenceBuf` is stopped with the address and the nearest symbol instead of
silently corrupting its neighbour. Misaligned accesses are allowed (the timing model
charges for them). Writes to code are faults: pentsim does not model self-modifying code.

`TracingMemory` is the same memory that also logs every access, for the Trace; a run that
does not record a Trace uses plain `Memory` and pays nothing for the log.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from pentsim.exec.faults import ExecFault
from pentsim.masm.errors import PentsimError

_FORMATS = {1: struct.Struct("<B"), 2: struct.Struct("<H"), 4: struct.Struct("<I"),
            8: struct.Struct("<Q")}


class MemoryFault(ExecFault):
    """An access outside every region (or a write to code). The runner adds the instruction."""

    def __init__(self, address: int, size: int, write: bool, reason: str = ""):
        kind = "write" if write else "read"
        super().__init__(reason or f"{kind} of {size} byte(s) at {address:#010x} is outside "
                                   "every memory region")
        self.address, self.size, self.write = address, size, write


@dataclass(eq=False, slots=True)
class Region:
    name: str
    base: int
    data: bytearray
    writable: bool = True

    @property
    def end(self) -> int:
        return self.base + len(self.data)


class Memory:
    """Named regions in one 32-bit address space, with a one-entry cache of the last region."""

    def __init__(self) -> None:
        self.regions: list[Region] = []
        self._last = Region("", 0, bytearray())  # no region yet: every access looks them up

    def add_region(self, name: str, base: int, size_or_data: int | bytes | bytearray,
                   writable: bool = True) -> Region:
        data = bytearray(size_or_data) if isinstance(size_or_data, int) else \
            bytearray(size_or_data)
        region = Region(name, base, data, writable)
        for other in self.regions:
            if region.base < other.end and other.base < region.end:
                raise PentsimError(f"region {name} at {base:#x} overlaps {other.name}")
        if base < 0 or region.end > 1 << 32:
            raise PentsimError(f"region {name} does not fit in the 32-bit address space")
        self.regions.append(region)
        self._last = region
        return region

    def region_named(self, name: str) -> Region | None:
        return next((r for r in self.regions if r.name == name), None)

    def find(self, address: int, size: int, write: bool = False) -> tuple[Region, int]:
        """The region holding [address, address+size) and the offset in it, or a fault."""
        r = self._last
        if not (r.base <= address and address + size <= r.base + len(r.data)):
            r = next((x for x in self.regions
                      if x.base <= address and address + size <= x.base + len(x.data)), None)
            if r is None:
                raise MemoryFault(address, size, write)
            self._last = r
        if write and not r.writable:
            raise MemoryFault(address, size, write, f"write of {size} byte(s) at "
                              f"{address:#010x} into code region {r.name} (self-modifying "
                              "code is not modelled)")
        return r, address - r.base

    def read(self, address: int, size: int) -> int:
        r = self._last  # the fast path: the same region as the last access
        off = address - r.base
        if off < 0 or off + size > len(r.data):
            r, off = self.find(address, size)
        if size == 10:
            return int.from_bytes(r.data[off:off + 10], "little")
        return _FORMATS[size].unpack_from(r.data, off)[0]

    def write(self, address: int, size: int, value: int) -> None:
        r = self._last
        off = address - r.base
        if off < 0 or off + size > len(r.data) or not r.writable:
            r, off = self.find(address, size, True)
        if size == 10:
            r.data[off:off + 10] = value.to_bytes(10, "little")
        else:
            _FORMATS[size].pack_into(r.data, off, value)

    def read_bytes(self, address: int, size: int) -> bytes:
        r, off = self.find(address, size)
        return bytes(r.data[off:off + size])

    def write_bytes(self, address: int, data: bytes) -> None:
        r, off = self.find(address, len(data), True) if data else (None, 0)
        if r is not None:
            r.data[off:off + len(data)] = data


class TracingMemory(Memory):
    """Memory that also appends (address, size, is_write) for every access to `log`."""

    def __init__(self) -> None:
        super().__init__()
        self.log: list[tuple[int, int, bool]] = []
        self.cw_loads: list[int] = []  # control words FLDCW loaded in the current step

    def read(self, address: int, size: int) -> int:
        self.log.append((address, size, False))
        return Memory.read(self, address, size)

    def write(self, address: int, size: int, value: int) -> None:
        self.log.append((address, size, True))
        Memory.write(self, address, size, value)
