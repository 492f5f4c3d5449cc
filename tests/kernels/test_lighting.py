"""The section 7 lighting: its fixed point against its float reference, and its rules."""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.kernels.scene import Scene
from pentsim.reference import lighting as ref
from pentsim.reference import textures as tx
from pentsim.render import lighting
from pentsim.render.image import channels
from pentsim.render.metrics import compare


@pytest.mark.parametrize("effect", [1, 2])
@pytest.mark.parametrize("fmt", ["565", "555"])
def test_fixed_point_is_close_to_the_float_reference(effect, fmt):
    """On the same texture and turbulence only the 8.8 arithmetic differs: Specular,
    effected and Kds * effected are floored to 1/256 (together < 3/256 of the factor),
    which moves a code below 64 by less than 0.75, plus the final rounding: so at most 1
    code (measured: about 30% of the pixels have a channel 1 code off, ~41 dB)."""
    scene = Scene("marble", 48, 32, fmt=fmt)
    pixels = tx.render(scene)[0]
    turb = tx.render_turbulence(scene)
    lit = lighting.apply(pixels, fmt, effect, turb)
    want = lighting.apply_ideal(pixels, fmt, effect, turb)
    c = compare(lit, want, fmt)
    assert max(c.max_error) <= 1, c.summary()
    assert c.differing_fraction < 0.4 and c.psnr > 38, c.summary()


def test_effects_brighten_by_the_specular_fraction():
    scene = Scene("wood", 32, 32)
    pixels = tx.render(scene)[0]
    lit = lighting.apply(pixels, "565", 1)
    red, lit_red = channels(pixels, "565")[..., 0], channels(lit, "565")[..., 0]
    big = red >= 10  # a code off by rounding moves the ratio of small codes a lot
    factor = lit_red[big] / red[big]
    assert factor.min() >= ref.KA - 0.06
    assert factor.max() <= ref.KA + ref.KDS + 0.06


def test_specular_is_interpolated_from_the_vertices():
    s = ref.specular(101, 101)
    assert abs(s[0, 0] - ref.vertex_specular(0, 0)) < 0.02
    assert abs(s[-1, -1] - ref.vertex_specular(1, 1)) < 0.02
    assert s.argmax() == 0 or s[0, 0] >= s[50, 50]  # the bump's peak is up-left


def test_effect_two_needs_turbulence_and_the_mask_keeps_background():
    pixels = np.full((4, 4), 0x7BEF, dtype=np.uint16)
    with pytest.raises(ValueError):
        lighting.apply(pixels, "565", 2)
    drawn = np.zeros((4, 4), dtype=bool)
    np.testing.assert_array_equal(lighting.apply(pixels, "565", 1, drawn=drawn), pixels)
    with pytest.raises(ValueError):
        lighting.apply(pixels, "565", 3)
