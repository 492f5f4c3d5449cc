"""The MASM front end: text to a laid-out `Program` with addresses and real encodings."""

from pentsim.masm.errors import MasmError, SourceLoc
from pentsim.masm.layout import assemble, assemble_text
from pentsim.masm.parser import parse_file, parse_text
from pentsim.masm.program import Program

__all__ = [
    "MasmError", "Program", "SourceLoc", "assemble", "assemble_text", "parse_file", "parse_text",
]
