"""Text to syntax tree: the Lark grammar, a thin transformer, and friendly parse errors.

The grammar lives in `grammar.lark` and is built once, lazily. The transformer only turns
tokens into `masm.ast` nodes; it resolves nothing. Lark's own exceptions never escape:
they become `MasmError`s with the location, the line, a caret and what was expected.
"""

from __future__ import annotations

import re
from dataclasses import replace
from functools import cache
from pathlib import Path

from lark import Lark, Token, Transformer_NonRecursive, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedToken, VisitError

from pentsim.masm import ast
from pentsim.masm.errors import MasmError, SourceLoc
from pentsim.masm.source import cut_after_end, read_listing

_REGION_BEGIN = re.compile(r";\s*PMMX-BEGIN\b\s*(\S*)", re.IGNORECASE)
_REGION_END = re.compile(r";\s*PMMX-END\b", re.IGNORECASE)
MAX_DUP_NESTING = 64  # DUP inside DUP: laying out deeper nests would recurse past Python's limit

# What a user should read instead of Lark's terminal names.
_EXPECTED_NAMES = {
    "NAME": "a name", "NUMBER": "a number", "REAL": "a real number", "STRING": "a string",
    "_NL": "end of line", "COMMENT": "a comment", "COMMA": "','", "COLON": "':'",
    "LSQB": "'['", "RSQB": "']'", "LPAR": "'('", "RPAR": "')'", "EQUAL": "'='",
    "PLUS": "'+'", "MINUS": "'-'", "STAR": "'*'", "SLASH": "'/'", "DOLLAR": "'$'",
    "QMARK": "'?'", "ST_I": "ST(i)", "DATA_KIND": "a data directive (DB, DW, DD …)",
    "FILENAME": "a file name", "DOT_DIRECTIVE": "a directive such as .DATA",
}


@cache
def _lark() -> Lark:
    return Lark.open(
        "grammar.lark", rel_to=__file__, parser="lalr", lexer="contextual",
        maybe_placeholders=True, cache=False,  # positions come from the tokens
    )


def parse_text(text: str, path: str = "<string>",
               warnings: list[str] | None = None) -> list[ast.Statement]:
    """Parse one listing (without following INCLUDEs) into statements in source order.

    Text after the END line is not parsed: MASM ignores it, and a warning (appended to
    `warnings`) says where it starts."""
    text, after_end = cut_after_end(text)
    if after_end is not None and warnings is not None:
        warnings.append(f"{path}:{after_end}:1: text after END is ignored (as MASM ignores it)")
    lines = text.splitlines()
    if not text.endswith("\n"):
        text += "\n"
    try:
        tree = _lark().parse(text)
        return _Builder(path, lines).transform(tree)
    except VisitError as e:
        if isinstance(e.orig_exc, MasmError):
            raise e.orig_exc from None
        raise
    except (UnexpectedToken, UnexpectedCharacters, UnexpectedEOF) as e:
        raise _syntax_error(e, path, lines) from None


def parse_file(path: str | Path, warnings: list[str] | None = None) -> list[ast.Statement]:
    """Parse the file at `path`; a file that is not a listing is a MasmError too."""
    return parse_text(read_listing(path), str(path), warnings)


def _expected(names: set[str]) -> str:
    if {"NAME", "NUMBER", "LSQB"} <= names:
        return "expected an operand (a register, a number, a name or [address])"
    shown = sorted({_EXPECTED_NAMES.get(n, n.lower() if n.isupper() else n) for n in names})
    if len(shown) > 8:
        shown = shown[:8] + ["…"]
    return "expected " + ", ".join(shown) if shown else ""


def _syntax_error(e: Exception, path: str, lines: list[str]) -> MasmError:
    line = getattr(e, "line", None) or len(lines)
    column = getattr(e, "column", None) or 1
    text = lines[line - 1] if 0 < line <= len(lines) else ""
    loc = SourceLoc(path, line, column, text)
    if isinstance(e, UnexpectedToken):
        token = e.token
        what = "end of line" if token.type == "_NL" else repr(str(token))
        return MasmError(f"unexpected {what}", loc, _expected(set(e.accepts or e.expected)))
    if isinstance(e, UnexpectedCharacters):
        char = text[column - 1] if column - 1 < len(text) else "?"
        return MasmError(f"unexpected character {char!r}", loc, _expected(set(e.allowed)))
    return MasmError("unexpected end of file", loc)


@v_args(inline=True)
class _Builder(Transformer_NonRecursive):
    """Tokens and subtrees to `masm.ast` nodes. Each method mirrors one grammar rule."""

    def __init__(self, path: str, lines: list[str]):
        super().__init__()
        self.path = path
        self.lines = lines
        self._dup_depth: dict[int, int] = {}  # id(Dup) -> how deep DUPs nest inside it

    def _loc(self, token: Token) -> SourceLoc:
        line = token.line or 1
        text = self.lines[line - 1] if 0 < line <= len(self.lines) else ""
        return SourceLoc(self.path, line, token.column or 1, text)

    # ---- file and lines -------------------------------------------------------------
    def start(self, *items):
        statements: list[ast.Statement] = []
        for item in items:
            if isinstance(item, Token) and item.type == "COMMENT":
                self._comment(item, statements)
            elif isinstance(item, list):
                statements.extend(item)
            else:
                statements.append(item)
        return statements

    def _comment(self, token: Token, statements: list[ast.Statement]) -> None:
        loc = self._loc(token)
        if m := _REGION_BEGIN.match(token):
            statements.append(ast.RegionBegin(m.group(1) or f"region@{loc.line}", loc))
        elif _REGION_END.match(token):
            statements.append(ast.RegionEnd(loc))
        elif statements:
            last = statements[-1]
            if isinstance(last, ast.Instruction | ast.DataDef) and last.loc.line == loc.line:
                statements[-1] = replace(last, comment=str(token)[1:].strip())

    def label(self, name: Token):
        return ast.Label(str(name), self._loc(name))

    def labelled(self, label, statement):
        return [label, statement]

    # ---- instructions and operands --------------------------------------------------
    def instruction(self, prefix: Token | None, mnemonic: Token, operands):
        return ast.Instruction(str(mnemonic).lower(), tuple(operands or ()),
                               self._loc(prefix if prefix is not None else mnemonic),
                               prefix=str(prefix).lower() if prefix is not None else None)

    def operands(self, *items):
        return list(items)

    def ptr(self, size: Token, _ptr, operand):
        return ast.Ptr(str(size).lower(), operand)

    def size(self, token: Token):
        return token

    def distance(self, keyword: Token, *rest):
        return ast.Distance(str(keyword).lower(), rest[-1])

    def seg_override(self, segment: Token, operand):
        return ast.SegOverride(str(segment).lower(), operand)

    def binop(self, left, op: Token, right):
        return ast.BinOp(str(op).lower(), left, right)

    def unop(self, op: Token, operand):
        return ast.UnOp(str(op).lower(), operand)

    def offset(self, _kw, operand):
        return ast.Offset(operand)

    def index(self, base, inner):
        return ast.Index(base, inner)

    def bracket(self, inner):
        return ast.Bracket(inner)

    def number(self, token: Token):
        return ast.Num(_parse_number(str(token)))

    def real(self, token: Token):
        return ast.Real(str(token))

    def string(self, token: Token):
        return ast.Str(str(token)[1:-1])

    def name(self, token: Token):
        return ast.Name(str(token), self._loc(token))

    def st_reg(self, token: Token):
        return ast.StReg(int(re.search(r"[0-7]", str(token)[2:]).group()))

    def here(self):
        return ast.Here()

    def undefined(self):
        return ast.Undefined()

    # ---- data -----------------------------------------------------------------------
    def data_def(self, name: Token | None, kind: Token, items):
        loc = self._loc(name if name is not None else kind)
        return ast.DataDef(str(name) if name is not None else None, str(kind).lower(),
                           tuple(items), loc)

    def data_items(self, *items):
        return list(items)

    def dup(self, count, dup: Token, items):
        depth = 1 + max((self._dup_depth.get(id(i), 0) for i in items), default=0)
        if depth > MAX_DUP_NESTING:
            raise MasmError(f"DUP is nested more than {MAX_DUP_NESTING} deep", self._loc(dup))
        node = ast.Dup(count, tuple(items))
        self._dup_depth[id(node)] = depth
        return node

    # ---- directives -----------------------------------------------------------------
    def proc(self, name: Token, _kw, *attrs):
        return ast.Proc(str(name), tuple(str(a).lower() for a in attrs), self._loc(name))

    def endp(self, name: Token, _kw):
        return ast.Endp(str(name), self._loc(name))

    def segment(self, name: Token, _kw, *attrs):
        return ast.Segment(str(name), tuple(str(a) for a in attrs), self._loc(name))

    def segment_attr(self, value):
        return str(value)

    def ends(self, name: Token, _kw):
        return ast.Ends(str(name), self._loc(name))

    def assign(self, name: Token, expr):
        return ast.Assign(str(name), expr, False, self._loc(name))

    def equ(self, name: Token, _kw, expr):
        return ast.Assign(str(name), expr, True, self._loc(name))

    def label_directive(self, name: Token, _kw, type_):
        return ast.LabelDirective(str(name), str(type_).lower(), self._loc(name))

    def dot_directive(self, token: Token, *args):
        return ast.DotDirective(str(token).lower(), tuple(str(a).lower() for a in args),
                                self._loc(token))

    def public(self, kw: Token, *names):
        return ast.Public(tuple(str(n) for n in names), self._loc(kw))

    def extern(self, kw: Token, *items):
        return ast.Extern(tuple(items), self._loc(kw))

    def extern_item(self, name: Token, type_):
        return (str(name), str(type_).lower() if type_ is not None else "")

    def align(self, kw: Token, expr):
        return ast.Align(expr, self._loc(kw))

    def include(self, kw: Token, filename: Token):
        return ast.Include(str(filename), self._loc(kw))

    def end(self, kw: Token, entry):
        return ast.End(str(entry) if entry is not None else None, self._loc(kw))


def _parse_number(text: str) -> int:
    """MASM integer literals: 0FFh, 1010b, 17o/17q, 42, 42d (the default radix is 10)."""
    body, suffix = text[:-1], text[-1].lower()
    if suffix == "h":
        return int(body, 16)
    if suffix in "by" and set(body) <= {"0", "1"} and body:
        return int(body, 2)
    if suffix in "oq":
        return int(body, 8)
    if suffix in "dt":
        return int(body, 10)
    return int(text, 10)
