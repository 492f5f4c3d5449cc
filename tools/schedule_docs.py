"""Regenerate the command output shown in docs/schedule.md.

The page shows `pentsim schedule` and `pentsim diff` run on the article's Z-buffer section
#2. Each output block follows a `<!-- schedule_docs: NAME -->` line; this script runs the
commands from the repository root (writing the schedule to a temporary folder shown as
`sched/`) and replaces those blocks. `tests/schedule/test_docs.py` checks that the page
is what this script would write, so a change to the scheduler or the timing model that
changes the numbers shows up as a failing test with this command as its fix.

    python3 -m tools.schedule_docs          # rewrite docs/schedule.md
    python3 -m tools.schedule_docs --check  # exit 1 if it is out of date
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import sys
import tempfile
from pathlib import Path

from pentsim.cli import main as pentsim

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs/schedule.md"
LISTING = "asm/article/zbuf_part2.asm"
SCHEDULE = ["schedule", LISTING, "--region", "zbuf_section2", "--warm", "--rename", "--out"]
_BLOCK = re.compile(r"(<!-- schedule_docs: (\w+) -->\n```\n)(.*?)(```)", re.DOTALL)


def _run(argv: list[str]) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = pentsim(argv)
    if code != 0:
        raise SystemExit(f"pentsim {' '.join(argv)} exited {code}")
    return out.getvalue()


def outputs() -> dict[str, str]:
    """What each block should hold: the schedule report, the scheduled section (its
    lines 35-82 without blank lines) and the diff."""
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        with tempfile.TemporaryDirectory() as folder:
            out = os.path.relpath(folder, ROOT) + "/"
            shown = {"report": _run([*SCHEDULE, out])}
            section = (Path(folder) / "zbuf_section2.inc").read_text().splitlines()[34:82]
            shown["section"] = "\n".join(line for line in section if line.strip()) + "\n"
            shown["diff"] = _run(["diff", LISTING, out + "zbuf_part2.asm", "--warm"])
            return {k: v.replace(out, "sched/") for k, v in shown.items()}
    finally:
        os.chdir(cwd)


def update(text: str, blocks: dict[str, str]) -> str:
    return _BLOCK.sub(lambda m: m.group(1) + blocks[m.group(2)] + m.group(4), text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only say if it is out of date")
    args = parser.parse_args(argv)
    text = DOC.read_text()
    new = update(text, outputs())
    if args.check:
        print("docs/schedule.md is up to date" if new == text else
              "docs/schedule.md is out of date: run python3 -m tools.schedule_docs")
        return 0 if new == text else 1
    DOC.write_text(new)
    print(f"wrote {DOC.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
