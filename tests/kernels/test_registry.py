"""The texture registry: every row names routines, passes and tables the asm has, and a new
row (registered here only) is drawn by the same harness, checked by the same twin and
offered by `pentsim render` with no other edit.

The new row, "grey", is the turbulence of SIMD_Gray (asm/kernels/simd_gray.asm) through
the turbulence passes, with its own fixed octave count and view. Its asm image is checked
against the twin found through the registry and, independently, against the fbm row drawn
with the same octaves and view (the same asm by another row).
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
import pytest

from pentsim.charts.methods import variants_program
from pentsim.kernels import registry
from pentsim.kernels.harness import load_kernels
from pentsim.kernels.scene import Scene
from pentsim.masm.errors import PentsimError
from pentsim.reference import textures as tx
from pentsim.render import command
from pentsim.scene.software import load_scene

GREY = registry.Texture(
    "grey", (registry.Variant("", "SIMD_Gray"),),
    {registry.FLAT: "turbulencePassMMX", registry.PERSPECTIVE: "turbulencePassPerspMMX"},
    (), ("grayTable",), tx.gray_twin, tx.gray_ideal, octaves=2, view_texels=8.0)


@pytest.fixture
def grey():
    registry.register(GREY)
    yield GREY
    registry.unregister(GREY.name)


def _same_as_fbm(scene: Scene) -> Scene:
    return dataclasses.replace(scene, texture="fbm", octaves=GREY.octaves,
                               span_texels=GREY.view_texels)


@pytest.mark.parametrize("perspective,zbuffer", [(False, False), (True, False), (False, True)])
def test_a_registered_texture_renders_through_the_harness(machines, grey, perspective, zbuffer):
    scene = Scene("grey", 13, 5, octaves=5, perspective=perspective, zbuffer=zbuffer)
    assert scene.pass_octaves == 2 and scene.view_texels == 8.0  # the row's, not the scene's
    result, _ = machines["565"].render(scene)
    twin, zbuf = tx.render(scene)
    np.testing.assert_array_equal(result.pixels, twin)
    fbm = _same_as_fbm(scene)
    np.testing.assert_array_equal(result.pixels, machines["565"].render(fbm)[0].pixels)
    np.testing.assert_array_equal(tx.ideal_render(scene), tx.ideal_render(fbm))
    if zbuffer:
        np.testing.assert_array_equal(result.zbuf, zbuf)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pentsim")
    command.add_parser(parser.add_subparsers(dest="command", required=True))
    return parser


def _render_options(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {a.dest: a for a in sub.choices["render"]._actions}


def test_the_render_command_offers_and_draws_a_registered_texture(tmp_path, capsys, grey):
    parser = _parser()
    options = _render_options(parser)
    assert "grey" in options["texture"].help
    assert tuple(options["variant"].choices) == registry.variant_names()
    args = parser.parse_args(["render", "GREY", "--size", "9x4", "--out",
                              str(tmp_path / "g.png")])
    assert args.handler(args) == 0
    text = capsys.readouterr().out
    assert "grey 9x4, 565, 2 octaves, affine" in text
    assert "exact twin: 0 mismatching pixels of 36" in text


def test_the_render_command_lists_the_registry():
    options = _render_options(_parser())
    for name in registry.names():
        assert name in options["texture"].help
    assert tuple(options["variant"].choices) == ("linear", "sqrt")
    with pytest.raises(PentsimError, match="unknown texture 'grey'"):
        command.scene_from_args(_parser().parse_args(["render", "grey"]))


@pytest.mark.parametrize("kernels", sorted(registry.KERNEL_SETS))
def test_every_row_names_what_the_asm_has(kernels):
    """Every kernel set has every row's passes and routines; a row's tables are those some
    set's routines read (the tuned wood reads sqrt10Table where the first reads sqrtTable)."""
    passes, variants = load_kernels(kernels).symbols, variants_program().symbols
    scene = load_scene().symbols  # scene.asm: the mixed-rendering scene's span passes
    for row in registry.rows():
        for mode, entry in row.passes.items():
            program = passes if mode in registry.REQUIRED_MODES else \
                scene if mode == registry.SCENE else variants
            assert program[entry].kind == "code", (row.name, entry)
        for v in row.variants:
            assert passes[v.routine].kind == "code", (row.name, v.routine)
        declared = [t for t in row.tables if t in passes]
        assert declared and all(passes[t].kind == "data" for t in declared), (row.name, kernels)


def test_every_table_is_declared_by_some_kernel_set():
    declared = {name for k in registry.KERNEL_SETS for name in load_kernels(k).symbols}
    for row in registry.rows():
        assert set(row.tables) <= declared, row.name


def test_kernel_sets():
    assert registry.DEFAULT_KERNELS == "tuned" and set(registry.KERNEL_SETS) == {"tuned",
                                                                                  "first"}
    assert registry.kernel_set("First") is registry.KERNEL_SETS["first"]
    with pytest.raises(PentsimError, match="unknown kernel set 'fast'"):
        registry.kernel_set("fast")


@pytest.mark.parametrize("change,message", [
    ({"name": "wood"}, "registered already"),
    ({"name": "Grey"}, "lower case"),
    ({"passes": {registry.FLAT: "turbulencePassMMX"}}, "no pass for perspective"),
    ({"variants": ()}, "variant"),
    ({"routine_coords": ("w",)}, "unknown coordinates w"),
    ({"tables": ("greyTable",)}, "writes no table greyTable"),
])
def test_a_malformed_row_is_refused(change, message):
    with pytest.raises(PentsimError, match=message):
        registry.register(dataclasses.replace(GREY, **change))
    assert "grey" not in registry.names()


def test_lookups_and_scene_checks():
    assert registry.texture("Wood") is registry.texture("wood")
    with pytest.raises(PentsimError, match="did you mean wood"):
        registry.texture("wod")
    with pytest.raises(PentsimError, match="no variant 'round'"):
        registry.texture("wood").variant("round")
    assert registry.texture("marble").variant("linear").routine == "SIMD_Marble"
    with pytest.raises(ValueError, match="'grey': expected one of noise, fbm, wood, marble"):
        Scene("grey", 4, 4)
    with pytest.raises(ValueError, match="variant 'round': expected one of linear, sqrt"):
        Scene("marble", 4, 4, variant="round")
