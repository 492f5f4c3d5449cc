"""Small scenes, and an independent ray caster of the cube (the exact geometry the
rasteriser and the Z-buffer approximate)."""

from __future__ import annotations

import numpy as np

from pentsim.scene import geometry

SMALL = {"width": 64, "height": 48, "object_size": 36, "frames": 4}


def small(**changes) -> geometry.SceneSpec:
    return geometry.SceneSpec(**{**SMALL, **changes})


def ray_cast(spec: geometry.SceneSpec, index: int) -> tuple[np.ndarray, np.ndarray]:
    """Where the cube is hit through each pixel centre, and its exact Z there (float,
    inf where missed): the slab method in the cube's own frame, written from its
    definition here (not the rasteriser's edge functions or planes)."""
    cam = geometry.camera(spec)
    rot = geometry.orientation(spec, index)
    centre = geometry.object_centre(spec, cam)
    half = geometry.RADIUS / np.sqrt(3.0)
    rays = cam.rays() @ rot  # in the cube's frame (rot is orthonormal)
    origin = (cam.position - centre) @ rot
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - origin) / rays
        t2 = (half - origin) / rays
    near = np.nanmax(np.minimum(t1, t2), axis=-1)
    far = np.nanmin(np.maximum(t1, t2), axis=-1)
    hit = (near <= far) & (near > 0)
    depth = np.where(hit, cam.depth(np.where(hit, near, 1.0)), np.inf)
    return hit, depth


def ray_cast_uv(spec: geometry.SceneSpec, index: int) -> tuple[np.ndarray, np.ndarray]:
    """The exact texel coordinates (u, v) where each pixel's ray meets the cube (nan where
    it misses): the hit point in the cube's frame, the face it lies on, and that face's
    corner coordinates (`geometry.face_uv`) interpolated bilinearly."""
    cam = geometry.camera(spec)
    rot = geometry.orientation(spec, index)
    centre = geometry.object_centre(spec, cam)
    half = geometry.RADIUS / np.sqrt(3.0)
    hit, depth = ray_cast(spec, index)
    rays = cam.rays() @ rot
    origin = (cam.position - centre) @ rot
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - origin) / rays
        t2 = (half - origin) / rays
    near = np.nanmax(np.minimum(t1, t2), axis=-1)
    point = origin + near[..., None] * rays  # on the cube's surface, in units of `half`
    corners = geometry.CORNERS * half
    uv = geometry.face_uv(spec)
    u = np.full(hit.shape, np.nan)
    v = np.full(hit.shape, np.nan)
    for f, face in enumerate(geometry.FACES):
        c0, c1, c3 = (corners[face[k]] for k in (0, 1, 3))
        e1, e2 = c1 - c0, c3 - c0  # the face's s and t directions
        s = (point - c0) @ e1 / (e1 @ e1)
        t = (point - c0) @ e2 / (e2 @ e2)
        normal = np.cross(e1, e2)
        on = hit & (np.abs((point - c0) @ normal) < 1e-9 * (normal @ normal) ** 0.5 + 1e-9)
        on &= (s >= -1e-9) & (s <= 1 + 1e-9) & (t >= -1e-9) & (t <= 1 + 1e-9)
        a, b, d = uv[f][0], uv[f][1], uv[f][3]  # corners (0,0), (1,0), (0,1)
        u = np.where(on, a[0] + s * (b[0] - a[0]) + t * (d[0] - a[0]), u)
        v = np.where(on, a[1] + s * (b[1] - a[1]) + t * (d[1] - a[1]), v)
    return u, v
