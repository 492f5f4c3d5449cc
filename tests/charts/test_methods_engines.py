"""The methods chart draws the same images on the batched engine as on the scalar one:
every texture variant, the division passes (x87, lane by lane) and the re-set-up
perspective variants (several calls a row) included."""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.charts import methods as mc

SIZE = (40, 3)


@pytest.fixture(scope="module")
def runners():
    return mc._Runner("565", "scalar"), mc._Runner("565", "batched")


@pytest.mark.parametrize("variant", [v for v in mc.variants() if v.family != mc.FTOL_FAMILY],
                         ids=lambda v: v.name)
def test_batched_images_are_the_scalar_ones(runners, variant):
    scalar, batched = runners
    scene = mc._scene(variant, *SIZE, "565")
    want = scalar.draw_image(variant, scene)
    got = batched.draw_image(variant, scene)
    assert got.shape == (SIZE[1], SIZE[0])
    assert np.array_equal(got, want)
    assert want.any()


def test_gain_images_are_the_same_on_both_engines():
    from pentsim.charts import stability_textures as st

    want = st.gain_image("wood", 7, 24, 3, engine="scalar")
    assert np.array_equal(st.gain_image("wood", 7, 24, 3), want)
