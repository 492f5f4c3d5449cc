"""`pentsim scene` and `pentsim chart scene` through `pentsim.cli.main`: outputs, the
report, and user errors (exit 2, a message, no traceback)."""

from __future__ import annotations

import csv

import pytest
from PIL import Image

from pentsim.cli import main
from pentsim.scene import chart

TINY = ["--frames", "2", "--size", "48x36", "--object-size", "26", "--octaves", "2"]


def test_scene_writes_a_gif_and_reports_the_budget(tmp_path, capsys):
    out = tmp_path / "s.gif"
    assert main(["scene", *TINY, "--out", str(out), "--report", "--mhz", "166"]) == 0
    text = capsys.readouterr().out
    gif = Image.open(out)
    assert gif.n_frames == 2 and gif.size == (48, 36)
    assert "exact twin: 0 mismatching pixels in 2 frames" in text
    assert "error of the estimate:" in text and "against every call timed" in text
    assert "mean at 233 MHz:" in text and "mean at 166 MHz:" in text
    assert "of a 30 fps frame" in text and "of a 60 fps frame" in text
    for column in ("fps@233", "fps@166", "30fps%", "60fps%", "measured"):
        assert column in text
    for routine in ("SIMD_Octave_UV", "per octave (/ 2)", "texture (SIMD_Marble_UV)",
                    "perspective set-up", "Z-buffer", "lighting (SIMD_Light)", "ftol",
                    "total"):
        assert routine in text
    assert "rule: 2 x " in text and "what the rule leaves out" in text


@pytest.mark.parametrize("options, frames", [(["--sheet"], 1), ([], 2)])
def test_scene_writes_pngs(tmp_path, capsys, options, frames):
    out = tmp_path / "s.png"
    assert main(["scene", *TINY, "--texture", "wood", "--variant", "linear", "--lighting",
                 "2", "--sample", "1", "--out", str(out), *options]) == 0
    png = Image.open(out)
    assert getattr(png, "n_frames", 1) == frames
    if options:
        assert png.size[0] > 2 * 48  # two frames side by side
    text = capsys.readouterr().out
    assert "wood (linear radius)" in text and "texture (SIMD_Wood_Linear_UV)" not in text
    assert "every call timed" in text and "error of the estimate" not in text


@pytest.mark.parametrize("argv, message", [
    (["--texture", "marbel"], "did you mean marble"),
    (["--size", "48by36"], "WIDTHxHEIGHT"),
    (["--object-size", "900"], "reach the camera"),
    (["--frames", "0"], "--frames"),
    (["--out", "x.jpg"], "FILE.gif"),
    (["--sheet", "--out", "x.gif"], "--sheet writes a PNG"),
    (["--sample", "0"], "--sample"),
    (["--mhz", "fast"], "--mhz"),
    (["--octaves", "11"], "--octaves"),
])
def test_scene_user_errors(capsys, argv, message):
    assert main(["scene", *TINY, *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


@pytest.mark.parametrize("argv, message", [
    (["--textures", "brick"], "--textures"), (["--octaves", "0"], "--octaves"),
    (["--poses", "x"], "--poses")])
def test_chart_scene_user_errors(capsys, argv, message):
    assert main(["chart", "scene", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_chart_scene_writes_its_answers(tmp_path, monkeypatch, capsys):
    """A small chart: one texture, two octave counts, a few sizes; the CSV holds the
    curves, the answers, the fitted models and a check whose prediction is within 5% of
    the frame with every call timed."""
    monkeypatch.setattr(chart, "CALIBRATION_SIZES", (40,))
    monkeypatch.setattr(chart, "CHECKS", (("marble", 3, 32), ("wood", 3, 32)))
    assert main(["chart", "scene", "--out", str(tmp_path), "--size", "96x72", "--textures",
                 "marble", "--octaves", "1,3", "--poses", "4"]) == 0
    text = capsys.readouterr().out
    assert "How big can a procedurally textured object be at 30 fps" in text
    rows = list(csv.DictReader((tmp_path / chart.CSV_NAME).open()))
    assert Image.open(tmp_path / chart.PNG_NAME).size[0] > 500
    kinds = {r["kind"] for r in rows}
    assert kinds == {"curve", "answer", "model", "check"}
    curves = [r for r in rows if r["kind"] == "curve"]
    assert {(r["texture"], r["octaves"]) for r in curves} == {("marble", "1"), ("marble", "3")}
    fps1 = [float(r["fps_233"]) for r in curves if r["octaves"] == "1"]
    fps3 = [float(r["fps_233"]) for r in curves if r["octaves"] == "3"]
    assert all(a > b for a, b in zip(fps1, fps3, strict=True))  # octaves cost
    assert fps1 == sorted(fps1, reverse=True)  # bigger objects cost more
    check = next(r for r in rows if r["kind"] == "check")
    assert abs(float(check["error_pct"])) < 5.0
    answers = [r for r in rows if r["kind"] == "answer"]
    assert len(answers) == 4 and all(r["object_size"] for r in answers)
