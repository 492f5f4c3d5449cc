"""The exact twin of a whole frame, from a SceneSpec: the hardware thread's frame, the
frame's spans, and `pentsim.reference.scene` with the texture's colour twin from its
registry row (the reference module never looks up the registry itself)."""

from __future__ import annotations

import numpy as np

from pentsim.kernels.tables import tables
from pentsim.reference import scene as reference
from pentsim.scene import geometry, hardware

FORMAT = "565"


def draw(spec: geometry.SceneSpec, frame: geometry.Frame, screen: np.ndarray,
         zbuf: np.ndarray) -> None:
    """Merge `frame`'s object into `screen` and `zbuf` (in place) as the asm does."""
    reference.draw_spans(frame.spans, spec.kind.twin, spec.variant, spec.octaves,
                         spec.lighting, screen, zbuf, tables(FORMAT, spec.seed))


def render(spec: geometry.SceneSpec, index: int) -> tuple[np.ndarray, np.ndarray]:
    """Frame `index` as the asm draws it: (pixels (H, W) uint16 RGB565, Z-buffer (H, W)
    int16), from the hardware thread's frame."""
    cam = geometry.camera(spec)
    screen, zbuf = hardware.draw(cam, geometry.object_centre(spec, cam))
    draw(spec, geometry.frame(spec, index, cam), screen, zbuf)
    return screen, zbuf
