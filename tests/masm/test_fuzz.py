"""Random and mutated listings: the assembler raises MasmError or succeeds, nothing else."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pentsim.masm import MasmError, assemble_text

ROOT = Path(__file__).resolve().parents[2]
LISTINGS = sorted((ROOT / "asm").rglob("*.asm")) + sorted((ROOT / "asm").rglob("*.inc"))
TOKENS = ["mov", "movq", "paddd", "fld", "eax", "mm0", "st(1)", "[", "]", "+", "*", ",", ":",
          "DWORD", "PTR", "OFFSET", "DUP", "(", ")", "?", "DD", "DB", "PROC", "ENDP",
          "SEGMENT", "ENDS", ".DATA", ".CODE", "EQU", "=", "$", "0FFh", "1010b", "'a'", "2.5",
          "x", "y", "; c", "\n", " ", "ALIGN", "INCLUDE", "END", "ret", "jnz", "x:", "NOT",
          "SHL", "MOD", "ST", "ds:", "-", "LABEL", "NEAR"]
FUZZ = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _assembles_or_says_why(text: str, path: Path) -> None:
    try:
        assemble_text(text, str(path))
    except MasmError as e:
        assert e.render()  # a message, not a crash while formatting it


@FUZZ
@given(st.lists(st.sampled_from(TOKENS), max_size=60).map(" ".join))
def test_random_token_soup(text):
    _assembles_or_says_why(".DATA\n.CODE\n" + text, ROOT / "asm" / "article" / "fuzz.asm")


@FUZZ
@given(st.text(max_size=200))
def test_random_characters(text):
    _assembles_or_says_why(text, ROOT / "asm" / "article" / "fuzz.asm")


@st.composite
def _mutated(draw):
    path = draw(st.sampled_from(LISTINGS))
    text = path.read_text(encoding="latin-1")
    for _ in range(draw(st.integers(1, 4))):
        at = draw(st.integers(0, len(text)))
        end = min(len(text), at + draw(st.integers(0, 12)))
        text = text[:at] + draw(st.sampled_from(TOKENS + ["", "9", "@", "\t"])) + text[end:]
    return path, text


@FUZZ
@given(_mutated())
def test_mutated_listings(case):
    path, text = case
    _assembles_or_says_why(text, path)
