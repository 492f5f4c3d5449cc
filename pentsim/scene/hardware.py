"""The hardware thread: the floor and the sky, drawn by a plain numpy ray caster.

It stands in for the 3-D card of the article's mixed rendering ("the hardware thread
uses a traditional rendering pipeline for the majority of the scene"): it fills the
screen and the Z-buffer before the software thread merges its object into them. Its
cost is the card's, not the CPU's, so it is not timed and not part of the frame budget.
Both the asm driver and the twin start each frame from what it draws.

Per pixel centre: the ray through it meets the floor plane y = 0 at view depth w (the
ray is scaled to depth 1, so w is its parameter), or misses it (the sky). The floor is a
checkerboard of tiles one object radius wide, with a soft shadow under the object and a
fade into the horizon colour with distance; the sky is a vertical gradient. Colours are
8-bit RGB packed into RGB565 the way the article's tables pack them (masked, not
rounded). Depth: the floor's `Camera.depth(w)`, floored and clamped to int16 (the floor
just below the camera is nearer than the near plane and gets the most negative depths,
which nothing of the object's can beat); the sky holds 32767, farther than any Z the
object can have.
"""

from __future__ import annotations

import numpy as np

from pentsim.kernels.tables import pack_rgb
from pentsim.scene.geometry import RADIUS, Camera

TILE_LIGHT = np.array([176, 164, 140])
TILE_DARK = np.array([104, 96, 84])
HORIZON = np.array([200, 210, 222])
ZENITH = np.array([60, 96, 164])
FADE_DISTANCE = 40.0  # in radii: the floor's colour halves toward the horizon per this
SHADOW_DEPTH = 0.5  # how much of the floor's light the object's shadow takes away
SKY_Z = 32767


def pack565(rgb: np.ndarray) -> np.ndarray:
    """8-bit RGB (..., 3) as RGB565 words, masked like the article's tables."""
    c = np.clip(np.asarray(rgb), 0, 255).astype(np.int64)
    return pack_rgb(c[..., 0] & 0xF8, c[..., 1] & 0xFC, c[..., 2] & 0xF8, "565")


def draw(cam: Camera, shadow_at: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The hardware thread's frame: (screen (H, W) uint16 RGB565, Z-buffer (H, W) int16).

    `shadow_at` is the object's centre (world); its shadow falls straight down."""
    rays = cam.rays()
    down = rays[..., 1] < 0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(down, -cam.position[1] / rays[..., 1], np.inf)
    hit = cam.position + np.where(down[..., None], t[..., None] * rays, 0.0)
    checker = (np.floor(hit[..., 0] / RADIUS) + np.floor(hit[..., 2] / RADIUS)) % 2
    floor = np.where(checker[..., None] == 0, TILE_LIGHT, TILE_DARK).astype(np.float64)
    if shadow_at is not None:
        r = np.hypot(hit[..., 0] - shadow_at[0], hit[..., 2] - shadow_at[2]) / RADIUS
        floor *= 1.0 - SHADOW_DEPTH * np.clip(1.2 - r, 0.0, 1.0)[..., None]
    fade = np.exp(-np.where(down, t, 0.0) / (FADE_DISTANCE * RADIUS))[..., None]
    floor = fade * floor + (1.0 - fade) * HORIZON
    height = np.clip(rays[..., 1] / np.linalg.norm(rays, axis=-1), 0.0, 1.0)[..., None]
    sky = (1.0 - height) * HORIZON + height * ZENITH
    screen = pack565(np.rint(np.where(down[..., None], floor, sky)))
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(down, np.floor(cam.depth(np.where(down, t, 1.0))), SKY_Z)
    zbuf = np.clip(z, -32768, SKY_Z).astype(np.int16)
    return screen, zbuf
