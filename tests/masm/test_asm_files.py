"""Every listing in asm/ parses, lays out, encodes as keystone does, and round-trips."""

from __future__ import annotations

from pathlib import Path

import pytest

from pentsim.masm import assemble, assemble_text, parse_file
from pentsim.masm.listing import to_source
from tests.masm.keystone_check import mismatch

ROOT = Path(__file__).resolve().parents[2]
ASM_FILES = sorted((ROOT / "asm").rglob("*.asm"))
INC_FILES = sorted((ROOT / "asm").rglob("*.inc"))


def _id(p: Path) -> str:
    return str(p.relative_to(ROOT))


def test_the_article_listings_are_there():
    names = {p.name for p in ASM_FILES + INC_FILES}
    assert {"zbuf_section1.inc", "zbuf_section2.inc", "zbuf_section3.inc",
            "zbuf_section4.inc", "fast_ftol.asm", "perspective_setup.asm"} <= names


@pytest.mark.parametrize("path", ASM_FILES, ids=_id)
def test_lays_out_with_code(path):
    program = assemble(path)
    assert program.instructions, "a runnable listing has instructions"
    addresses = [i.address for i in program.instructions]
    assert addresses == sorted(addresses)
    for a, b in zip(program.instructions, program.instructions[1:]):
        assert a.next_address <= b.address


@pytest.mark.parametrize("path", INC_FILES, ids=_id)
def test_fragments_parse(path):
    assert parse_file(path)


@pytest.mark.parametrize("path", ASM_FILES, ids=_id)
def test_encodings_agree_with_keystone(path):
    problems = [m for i in assemble(path).instructions if (m := mismatch(i))]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", ASM_FILES, ids=_id)
def test_round_trip(path, tmp_path):
    first = assemble(path)
    second = assemble_text(to_source(first), str(tmp_path / "again.asm"))
    shape = lambda p: [(i.address, i.mnemonic, i.operands, i.encoding, i.regions, i.proc)  # noqa: E731
                       for i in p.instructions]
    assert shape(second) == shape(first)
    assert [(s.name, s.base, bytes(s.data)) for s in second.segments] == \
        [(s.name, s.base, bytes(s.data)) for s in first.segments]
    kept = lambda p: {n: (s.kind, s.value, s.size) for n, s in p.symbols.items()  # noqa: E731
                      if s.kind != "equate"}
    assert kept(second) == kept(first)


@pytest.mark.parametrize("path", ASM_FILES + INC_FILES, ids=_id)
def test_pentsim_parse_shows_addresses_and_encodings(path, capsys):
    from pentsim.cli import main

    assert main(["parse", str(path)]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines()
            if line[:8].strip() and not line.startswith(";")]
    assert rows, "at least one laid-out line"
    for row in rows:
        address, encoding = row[:8], row[10:36].split()
        assert int(address, 16) >= 0x00400000
        assert all(len(b) == 2 and int(b, 16) >= 0 for b in encoding[:8] if b != "…")
