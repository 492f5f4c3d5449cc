"""tools/bench_versions: the driver on this tree alone (what it records and times, against
in-process runs), the CLI's errors, and the baseline worktree's clean-up. The two-revision
run itself is `python3 -m tools.bench_versions` (minutes), not a test."""

from __future__ import annotations

import json
import struct
import subprocess
import sys

import pytest

from pentsim.exec import Machine
from pentsim.kernels.harness import KernelMachine, load_kernels
from pentsim.masm import assemble
from pentsim.timing import Options, make_model
from tools import bench_versions
from tools.bench_versions import ROOT, Side


@pytest.fixture
def side(request):
    """The driver on this tree for the workloads the test names."""
    driver = Side("current", ROOT, rows=1, wall=False, only=request.param)
    yield driver
    driver.close()


@pytest.mark.parametrize("side", [["zbuf_scanline"]], indirect=True)
def test_driver_records_and_times_the_scanline_as_an_in_process_run_does(side):
    program = assemble(ROOT / "asm/article/zbuf_scanline.asm")
    machine = Machine(program, trace=True)
    machine.write("n_pixels", struct.pack("<I", 256))
    machine.write("colors", bytes(range(256)) * 2)
    trace = machine.call("zbuf_scanline").trace
    clocks = make_model("full", program, Options(memo=False)).run(trace).clocks

    header = side.header
    assert header["pentsim"] == str(ROOT / "pentsim")  # its own tree's package
    assert header["configs"] == ["full", "full memo"]
    assert [(w["key"], w["instructions"]) for w in header["workloads"]] == \
        [("zbuf_scanline", len(trace))]
    assert len(trace) > 256  # a scanline of 256 pixels, several instructions each
    for _ in range(2):  # a fresh model each round: the same clocks
        result = side.time(0)
        assert result["clocks"] == {"full": clocks, "full memo": clocks}
        assert all(s > 0 for s in result["seconds"].values())


@pytest.mark.parametrize("side", [["marble"]], indirect=True)
def test_driver_runs_the_first_written_marble_pass_as_the_harness_does(side):
    """Same arguments, tables and screen buffer as the harness's machine: the same steps."""
    harness = KernelMachine("565", load_kernels("first"))
    fixed = lambda texels: round(texels * (1 << 22)) & 0xFFFFFFFF  # noqa: E731 - 10.22
    harness.call("marblePassMMX", (fixed(-1.5), fixed(0.6), fixed(1 / 80), fixed(1 / 320),
                                   220, harness.screen, 3))
    header = side.header
    assert header["kernels"] == "asm/kernels/first/passes.asm"
    assert [w["instructions"] for w in header["workloads"]] == [harness.steps]
    assert harness.steps > 220 * 3  # three octaves per pixel


def test_an_unknown_revision_is_a_clear_error():
    done = subprocess.run([sys.executable, "-m", "tools.bench_versions", "--baseline",
                           "no-such-revision"], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 2
    assert "error: unknown revision 'no-such-revision'" in done.stderr
    assert "Traceback" not in done.stderr and done.stdout == ""


def test_git_missing_is_a_clear_error(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("PATH", str(tmp_path))  # a directory without git
    assert bench_versions.main(["--baseline", "HEAD"]) == 2
    assert "error: git is not on PATH" in capsys.readouterr().err


def _worktrees() -> str:
    return bench_versions.git("worktree", "list", "--porcelain")


def test_the_worktree_is_removed_when_the_run_fails():
    commit = bench_versions.resolve("HEAD")
    with pytest.raises(RuntimeError, match="the run failed"):
        with bench_versions.worktree(commit) as tree:
            assert (tree / "pentsim/timing").is_dir()
            assert bench_versions.git("rev-parse", "HEAD", cwd=tree) == commit
            assert str(tree) in _worktrees()
            raise RuntimeError("the run failed")
    assert not tree.exists() and not tree.parent.exists()
    assert str(tree) not in _worktrees()


class FakeSide:
    """A driver that answers at once: `seconds` per workload key, every call logged."""

    def __init__(self, label: str, seconds: dict[str, float], log: list):
        self.label, self.seconds, self.log = label, seconds, log
        self.header = {"workloads": [{"key": k, "name": k, "instructions": 1000}
                                     for k in seconds]}

    def time(self, index: int) -> dict:
        key = list(self.seconds)[index]
        self.log.append((self.label, key))
        return {"key": key, "seconds": {"full": self.seconds[key]}, "clocks": {"full": 7}}


def test_rounds_alternate_which_side_goes_first_and_short_workloads_get_more():
    log = []
    sides = [FakeSide("baseline", {"long": 3.0, "short": 0.5}, log),
             FakeSide("current", {"long": 2.0, "short": 0.4}, log)]
    results = bench_versions.run_rounds(sides, repeat=3)
    rounds = 3  # the long workload: at least --repeat
    assert log[:2 * rounds] == [("baseline", "long"), ("current", "long"),
                                ("current", "long"), ("baseline", "long"),
                                ("baseline", "long"), ("current", "long")]
    short = round(bench_versions.ROUND_SECONDS / 0.5)  # until the baseline ran that long
    assert len(log) == 2 * (rounds + short)
    compared = bench_versions.Comparison("short", *results["short"])
    assert compared.paired == [0.5 / 0.4] * short  # current over baseline instructions/s
    assert compared.quartiles() == pytest.approx((1.25, 1.25, 1.25))
    assert results["long"][1].rate("full") == 1000 / 2.0


def test_driver_count_mode_records_and_runs_the_workloads_it_is_given():
    """--instructions runs the driver under valgrind in these two modes: both record the
    same steps, and "run" also times them (its output says how many steps were timed)."""
    steps = {}
    for mode in ("record", "run"):
        spec = {"tree": str(ROOT), "rows": 1, "mmx_loop": "", "wall": False,
                "only": ["zbuf_scanline"], "count": mode}
        done = subprocess.run([sys.executable, str(bench_versions.DRIVER), json.dumps(spec)],
                              capture_output=True, text=True, cwd=ROOT, check=True)
        steps[mode] = json.loads(done.stdout)["steps"]
    program = assemble(ROOT / "asm/article/zbuf_scanline.asm")
    machine = Machine(program, trace=True)
    machine.write("n_pixels", struct.pack("<I", 256))
    machine.write("colors", bytes(range(256)) * 2)
    n = len(machine.call("zbuf_scanline").trace)
    assert steps == {"record": n, "run": n}


def test_instructions_without_valgrind_is_a_clear_error(monkeypatch, capsys):
    monkeypatch.setattr(bench_versions, "VALGRIND", "valgrind-that-is-not-installed")
    assert bench_versions.main(["--instructions"]) == 2
    err = capsys.readouterr().err
    assert "needs valgrind" in err and "Traceback" not in err
