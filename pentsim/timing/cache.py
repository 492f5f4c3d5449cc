"""A set-associative L1 cache with LRU replacement: which accesses hit, and what they evict.

Geometry from docs/timing-rules.md#cache.data: P55C 16 KB 4-way, P54C 8 KB 2-way, both with 32-byte
lines and 128 sets (set = address bits 5-11). Physical = linear here (flat model). No
write-allocate: a write miss does not bring the line in ([A00 §7]).
"""

from __future__ import annotations

LINE = 32  # bytes; `address >> 5` below is the line number


class Cache:
    def __init__(self, size: int, ways: int):
        self.ways = ways
        self.sets = size // (LINE * ways)
        self.lines: list[list[int]] = [[] for _ in range(self.sets)]  # MRU last
        self.hits = self.misses = 0

    def lines_of(self, address: int, size: int) -> range:
        return range(address // LINE, (address + max(size, 1) - 1) // LINE + 1)

    def read(self, address: int, size: int) -> int:
        """Touch the lines of a read; return how many missed (and are now filled)."""
        line = address >> 5
        if (address + size - 1) >> 5 == line:  # the usual case: one line
            ways = self.lines[line % self.sets]
            if ways and ways[-1] == line:  # (`_touch`'s first case, inline: the usual one)
                self.hits += 1
                return 0
            return 0 if self._touch(line, True) else 1
        return sum(0 if self._touch(n, True) else 1 for n in self.lines_of(address, size))

    def write(self, address: int, size: int) -> int:
        """A write: hits update LRU; misses are returned and not allocated."""
        line = address >> 5
        if (address + size - 1) >> 5 == line:
            ways = self.lines[line % self.sets]
            if ways and ways[-1] == line:
                self.hits += 1
                return 0
            return 0 if self._touch(line, False) else 1
        return sum(0 if self._touch(n, False) else 1 for n in self.lines_of(address, size))

    def _touch(self, line: int, allocate: bool) -> bool:
        ways = self.lines[line % self.sets]
        if ways and ways[-1] == line:  # already the most recently used
            self.hits += 1
            return True
        if line in ways:
            ways.remove(line)
            ways.append(line)
            self.hits += 1
            return True
        self.misses += 1
        if allocate:
            if len(ways) >= self.ways:
                ways.pop(0)
            ways.append(line)
        return False
