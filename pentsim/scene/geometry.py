"""The scene's geometry: camera, the rotating cube, and its triangles cut into spans.

Everything here is float numpy and is shared: the asm driver (`pentsim.scene.software`)
and the twin (`pentsim.reference.scene`) draw the very same spans from the very same
float set-up, and the hardware thread (`pentsim.scene.hardware`) uses the same camera
and depth mapping.

World: y up, the floor is the plane y = 0. The object is a cube whose bounding sphere has
radius R = 1; `SceneSpec.object_size` is that sphere's diameter on screen in pixels, which
sets the camera distance d (the silhouette of a sphere at distance d has angular radius
asin(R / d), so its screen radius is f R / sqrt(d^2 - R^2)). The camera looks at the point
`elevation` radii above the floor from distance d, pitched down by PITCH; the cube's
centre sits there (moved by `offset` across the screen), and frame k of N turns it by
2 pi k / N about AXIS, so the animation loops.

Screen: pixel (i, j) has its centre at (i + 0.5, j + 0.5); x to the right, y down; the
focal length f gives a horizontal field of view of FOV_DEGREES.

Depth (what the Z-buffer holds): z(w) = ZMAX (1 - near / w) / (1 - near / far) for view
depth w, so near -> 0 and far -> ZMAX, smaller is nearer, as the article's template wants
(a pixel is drawn where the new Z is less than the old). z is an affine function of 1/w,
and 1/w of a plane is affine in screen x, y, so across a triangle z is exactly affine:
the template's z_start + p dz is exact up to 16.16 rounding. near is half the distance to
the object's nearest possible point, far 200 d.

Rasterising (the software thread's, in float as a 1998 C set-up would do it): a
triangle covers the pixel centres inside it, with half-open rules (a centre on a left or
top edge is in, on a right or bottom edge out), so the two triangles of a face share no
pixel and leave no gap. Each row of a triangle with a centre inside its y range is a
scanline, clipped to the screen (x to 0 .. W; rows to 0 .. H - 1); a scanline that holds
no pixel centre after clipping is a span of 0 pixels, which the driver still calls (the
pass draws nothing). Scanlines are cut into spans of at most SPAN pixels (the article's
"sub-divide each long scanline into shorter segments"), each with its own set-up:

* u, v: perspective-correct texel coordinates, u = (u/w) / (1/w) with u/w and 1/w affine
  in screen space, approximated along the span by the article's quadratic (Table 1:
  U_p = u + p du + p(p-1)/2 ddu), the parabola through the exact values at the span's
  first, middle and last pixel;
* z, dz: the exact depth at pixel 0 and its step;
* spec, dspec: the specular term (N_i . L)^n evaluated at the vertices and interpolated
  over the triangle (Gouraud, linear in screen space), at pixel 0 and its step; N_i are
  the cube's corner normals, so the highlight runs smoothly across edges.

The ten values are scaled to the fixed-point units the asm wants (10.22, 16.16, Q14) and
stored as float32, as the C set-up would hand them to fast_ftol (`SPAN_FIELDS`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from pentsim.kernels import registry
from pentsim.kernels.scene import PERSPECTIVE_SPAN
from pentsim.kernels.tables import SEED
from pentsim.reference.lighting import SPEC_EXPONENT

EFFECTS = (0, 1, 2)  # 0: no lighting; 1, 2: the article's effects #1 and #2
SPAN = PERSPECTIVE_SPAN  # pixels per span (a perspective pass's re-set-up distance)
FOV_DEGREES = 60.0  # horizontal field of view
PITCH_DEGREES = 18.0  # the camera looks down by this much
RADIUS = 1.0  # the object's bounding sphere
ZMAX = 32000  # depth of the far plane (int16 Z-buffer; 16.16 values stay below 2^31)
FAR_FACTOR = 200.0  # far = 200 d
AXIS = np.array([0.35, 1.0, 0.25]) / np.linalg.norm([0.35, 1.0, 0.25])  # of the turn
TILT = (0.45, 0.3)  # radians about x, then z: the cube's pose at frame 0 (no face on)
LIGHT = np.array([-0.45, 0.8, -0.55]) / np.linalg.norm([-0.45, 0.8, -0.55])  # to the light
FACE_SHARE = 0.5  # a face spans this share of the texture's render view (its view_texels)
FACE_ORIGINS = (0.0, 8.0)  # faces start at seeded texel offsets in this range
UV_ONE, Z_ONE, SPEC_ONE = 1 << 22, 1 << 16, 1 << 14  # the asm's fixed-point units
SPAN_FIELDS = ("u", "v", "du", "dv", "ddu", "ddv", "z", "dz", "spec", "dspec")
FIELD_UNITS = (UV_ONE,) * 6 + (Z_ONE,) * 2 + (SPEC_ONE,) * 2
MAX_SIZE = 4096
MIN_OBJECT, DEFAULT_OBJECT = 4, 120

# The cube: corners (x, y, z in {-1, 1}) and faces as corner indices, counter-clockwise
# seen from outside.
CORNERS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
FACES = ((0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3))
FACE_ST = ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))  # texture corners of a face

SPAN_DTYPE = np.dtype([("y", np.int32), ("x0", np.int32), ("n", np.int32),
                       ("floats", np.float32, (len(SPAN_FIELDS),))])


def textures() -> tuple[str, ...]:
    """The registry's textures that have a scene pass (scene.asm)."""
    return tuple(r.name for r in registry.rows() if registry.SCENE in r.passes)


def focal_length(width: int) -> float:
    """The focal length in pixels of a FOV_DEGREES horizontal field of view."""
    return width / 2 / np.tan(np.radians(FOV_DEGREES) / 2)


def max_object_size(width: int) -> int:
    """The largest object (screen diameter, pixels) whose nearest point stays 1.5 radii
    in front of the camera (d >= 2.5 R)."""
    return int(2 * focal_length(width) * RADIUS / np.sqrt(2.5 ** 2 - 1))


@dataclass(frozen=True)
class SceneSpec:
    """What `pentsim scene` draws: size, object, texture, lighting, animation."""

    width: int = 320
    height: int = 240
    frames: int = 24
    object_size: int = DEFAULT_OBJECT  # screen diameter of the bounding sphere, pixels
    texture: str = "marble"  # a registry texture with a scene pass (`textures()`)
    variant: str = "sqrt"  # for a texture with variants (wood); others ignore it
    octaves: int = 3
    lighting: int = 2  # 0, 1 or 2
    seed: int = SEED  # the noise lattice and the faces' texture offsets
    elevation: float = 1.3  # the centre's height above the floor in radii (< 1: dips in)
    offset: tuple[float, float] = (0.0, 0.0)  # the centre on screen, in half-sizes

    def __post_init__(self) -> None:
        if self.texture not in textures():
            raise ValueError(f"texture {self.texture!r}: expected one of "
                             f"{', '.join(textures())}")
        variants = self.kind.variant_names
        if variants and self.variant not in variants:
            raise ValueError(f"variant {self.variant!r}: expected one of {', '.join(variants)}")
        if not (4 <= self.width <= MAX_SIZE and 1 <= self.height <= MAX_SIZE):
            raise ValueError(f"size {self.width}x{self.height}: width 4..{MAX_SIZE}, height "
                             f"1..{MAX_SIZE}")
        if self.frames < 1:
            raise ValueError(f"frames {self.frames}: at least 1")
        if self.octaves < 1:
            raise ValueError(f"octaves {self.octaves}: at least 1")
        if self.lighting not in EFFECTS:
            raise ValueError(f"lighting {self.lighting}: 0 (none), 1 or 2")
        if not MIN_OBJECT <= self.object_size <= self.max_object_size:
            raise ValueError(f"object size {self.object_size}: {MIN_OBJECT}.."
                             f"{self.max_object_size} pixels at width {self.width} (a "
                             "bigger object would reach the camera)")

    @property
    def kind(self) -> registry.Texture:
        """The texture's registry row: its scene pass, colour routine and twin."""
        return registry.texture(self.texture)

    @property
    def pass_entry(self) -> str:
        """scene.asm's span pass for the texture."""
        return self.kind.passes[registry.SCENE]

    @property
    def pass_args(self) -> tuple[int, ...]:
        """What the pass takes after its record, octaves and effect (wood: linear)."""
        return self.kind.variant(self.variant).pass_args

    @property
    def colour_routine(self) -> str:
        """The colour routine the scene pass calls: the variant's _UV (perspective) form."""
        return self.kind.variant(self.variant).routine + "_UV"

    @property
    def focal(self) -> float:
        return focal_length(self.width)

    @property
    def max_object_size(self) -> int:
        return max_object_size(self.width)

    @property
    def distance(self) -> float:
        """Camera to object centre, from the object's screen size."""
        return RADIUS * float(np.sqrt(1 + (2 * self.focal / self.object_size) ** 2))


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: position, orthonormal right / up / forward, focal length in
    pixels, screen size, and the near and far planes of the depth mapping."""

    position: np.ndarray
    right: np.ndarray
    up: np.ndarray
    forward: np.ndarray
    focal: float
    width: int
    height: int
    near: float
    far: float

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Screen x, y and view depth w of world points (..., 3)."""
        rel = np.asarray(points, dtype=np.float64) - self.position
        w = rel @ self.forward
        x = self.width / 2 + self.focal * (rel @ self.right) / w
        y = self.height / 2 - self.focal * (rel @ self.up) / w
        return x, y, w

    def rays(self) -> np.ndarray:
        """The direction through every pixel centre, (H, W, 3), scaled so that its view
        depth is 1 (a point at parameter t along it has w = t)."""
        j, i = np.mgrid[0:self.height, 0:self.width]
        a = (i + 0.5 - self.width / 2) / self.focal
        b = -(j + 0.5 - self.height / 2) / self.focal
        return self.forward + a[..., None] * self.right + b[..., None] * self.up

    def depth(self, w) -> np.ndarray:
        """The Z-buffer's depth (float, before flooring) of view depth w."""
        w = np.asarray(w, dtype=np.float64)
        return ZMAX * (1.0 - self.near / w) / (1.0 - self.near / self.far)


def camera(spec: SceneSpec) -> Camera:
    d = spec.distance
    pitch = np.radians(PITCH_DEGREES)
    forward = np.array([0.0, -np.sin(pitch), np.cos(pitch)])
    up = np.array([0.0, np.cos(pitch), np.sin(pitch)])
    right = np.array([1.0, 0.0, 0.0])
    target = np.array([0.0, spec.elevation * RADIUS, 0.0])
    return Camera(target - d * forward, right, up, forward, spec.focal, spec.width,
                  spec.height, near=0.5 * (d - RADIUS), far=FAR_FACTOR * d)


def object_centre(spec: SceneSpec, cam: Camera) -> np.ndarray:
    """The cube's centre: the camera's target, moved across the screen by `offset`."""
    d = spec.distance
    target = cam.position + d * cam.forward
    half_w = d * (spec.width / 2) / cam.focal
    half_h = d * (spec.height / 2) / cam.focal
    return target + spec.offset[0] * half_w * cam.right - spec.offset[1] * half_h * cam.up


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation matrix."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def orientation(spec: SceneSpec, frame: int) -> np.ndarray:
    """The cube's rotation at `frame`: the tilt, then the frame's share of a full turn."""
    tilt = _rotation(np.array([0.0, 0.0, 1.0]), TILT[1]) @ \
        _rotation(np.array([1.0, 0.0, 0.0]), TILT[0])
    return _rotation(AXIS, 2 * np.pi * frame / spec.frames) @ tilt


def face_uv(spec: SceneSpec) -> np.ndarray:
    """Texel coordinates (6 faces, 4 corners, 2) of the faces: each face spans FACE_SHARE
    of the texture's render view (two marble veins; ten wood rings) from a seeded origin
    in FACE_ORIGINS, so every face shows a different part of the texture (for wood mostly
    side grain, the rings' centre being off the face)."""
    rng = np.random.default_rng(spec.seed)
    extent = FACE_SHARE * spec.kind.view_texels
    origin = rng.uniform(*FACE_ORIGINS, (len(FACES), 1, 2))
    return origin + np.array(FACE_ST)[None] * extent


@dataclass(frozen=True)
class Triangle:
    """A front-facing triangle on screen: per vertex the screen position, view depth w,
    texel coordinates and specular term, ordered so that its signed area is positive."""

    xy: np.ndarray  # (3, 2)
    w: np.ndarray  # (3,)
    uv: np.ndarray  # (3, 2)
    spec: np.ndarray  # (3,)


def triangles(spec: SceneSpec, cam: Camera, frame: int) -> list[Triangle]:
    """The cube's front-facing triangles at `frame` (two per visible face)."""
    rot = orientation(spec, frame)
    centre = object_centre(spec, cam)
    half = RADIUS / np.sqrt(3.0)
    world = centre + (CORNERS * half) @ rot.T
    normals = (CORNERS / np.sqrt(3.0)) @ rot.T
    vertex_spec = np.maximum(normals @ LIGHT, 0.0) ** SPEC_EXPONENT
    x, y, w = cam.project(world)
    if np.any(w <= cam.near):
        raise ValueError("the object reaches the near plane")
    uv = face_uv(spec)
    out = []
    for f, face in enumerate(FACES):
        outward = world[list(face)].mean(axis=0) - centre
        if outward @ (world[face[0]] - cam.position) >= 0:
            continue  # faces away from the camera
        for tri in ((0, 1, 2), (0, 2, 3)):
            idx = [face[k] for k in tri]
            xy = np.stack([x[idx], y[idx]], axis=1)
            t = Triangle(xy, w[idx], uv[f][list(tri)], vertex_spec[idx])
            out.append(t if _area(xy) > 0 else _reversed(t))
    return out


def _area(xy: np.ndarray) -> float:
    (x0, y0), (x1, y1), (x2, y2) = xy
    return float((x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0))


def _reversed(t: Triangle) -> Triangle:
    order = [0, 2, 1]
    return Triangle(t.xy[order], t.w[order], t.uv[order], t.spec[order])


def _planes(xy: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Coefficients (a_x, a_y, a_0) of the planes a(x, y) through the vertex values
    (3, k): shape (3, k)."""
    m = np.column_stack([xy, np.ones(3)])
    return np.linalg.solve(m, values)


def _pixel_range(xy: np.ndarray, yc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For row centres yc: the first and one-past-last pixel whose centre is inside the
    triangle (half-open: lo <= x + 0.5 < hi), unclipped."""
    lo = np.full(yc.shape, -np.inf)
    hi = np.full(yc.shape, np.inf)
    empty = np.zeros(yc.shape, dtype=bool)
    for a, b in ((0, 1), (1, 2), (2, 0)):
        (ax, ay), (bx, by) = xy[a], xy[b]
        coef = -(by - ay)  # inside: coef x + rest >= 0
        rest = (bx - ax) * (yc - ay) + (by - ay) * ax
        if coef > 0:
            lo = np.maximum(lo, -rest / coef)
        elif coef < 0:
            hi = np.minimum(hi, -rest / coef)
        else:
            empty |= rest < 0
    first = np.ceil(lo - 0.5)
    last = np.ceil(hi - 0.5)
    last = np.where(empty, first, last)
    return first, last


def triangle_spans(tri: Triangle, cam: Camera) -> np.ndarray:
    """The spans of a triangle (SPAN_DTYPE), top row first, with their float set-up."""
    ys = tri.xy[:, 1]
    j0 = max(int(np.ceil(ys.min() - 0.5)), 0)
    j1 = min(int(np.ceil(ys.max() - 0.5)), cam.height)  # rows j0 .. j1-1
    if j1 <= j0:
        return np.zeros(0, dtype=SPAN_DTYPE)
    rows = np.arange(j0, j1)
    yc = rows + 0.5
    first, last = _pixel_range(tri.xy, yc)
    x0 = np.clip(first, 0, cam.width).astype(np.int64)
    x1 = np.clip(last, 0, cam.width).astype(np.int64)
    lengths = np.maximum(x1 - x0, 0)
    pieces = np.maximum(1, -(-lengths // SPAN))
    row = np.repeat(np.arange(len(rows)), pieces)
    k = np.arange(len(row)) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    start = x0[row] + SPAN * k
    n = np.clip(lengths[row] - SPAN * k, 0, SPAN)
    start = np.where(n > 0, start, np.minimum(start, cam.width - 1))
    out = np.zeros(len(row), dtype=SPAN_DTYPE)
    out["y"], out["x0"], out["n"] = rows[row], start, n
    out["floats"] = _setup(tri, cam, start.astype(np.float64), yc[row], n)
    return out


def _setup(tri: Triangle, cam: Camera, x0: np.ndarray, yc: np.ndarray,
           n: np.ndarray) -> np.ndarray:
    """The ten fixed-point-scaled floats of each span (see the module docstring)."""
    q = 1.0 / tri.w
    values = np.column_stack([q, tri.uv[:, 0] * q, tri.uv[:, 1] * q, cam.depth(tri.w),
                              tri.spec])
    plane = _planes(tri.xy, values)  # (3, 5): columns q, u/w, v/w, z, spec

    def at(p: np.ndarray, col: int) -> np.ndarray:
        x = x0 + p + 0.5
        return plane[0, col] * x + plane[1, col] * yc + plane[2, col]

    last = np.maximum(n - 1, 1).astype(np.float64)
    coeffs = []
    for col in (1, 2):  # u, v: the parabola through pixels 0, last / 2, last
        f0, fm, fl = (at(p, col) / at(p, 0) for p in (0 * last, last / 2, last))
        c2 = 2.0 * (f0 - 2.0 * fm + fl) / (last * last)
        c1 = (fl - f0) / last - c2 * last
        coeffs.append((f0, c1 + c2, 2.0 * c2))  # Table 1: u, du, ddu
    (u, du, ddu), (v, dv, ddv) = coeffs
    zero = np.zeros_like(x0)
    z, spec = at(zero, 3), at(zero, 4)
    dz = np.full_like(x0, plane[0, 3])
    dspec = np.full_like(x0, plane[0, 4])
    fields = np.column_stack([u, v, du, dv, ddu, ddv, z, dz, spec, dspec])
    return (fields * np.array(FIELD_UNITS, dtype=np.float64)).astype(np.float32)


@dataclass(frozen=True)
class Frame:
    """One frame's software-thread work: its triangles' spans, in drawing order."""

    index: int
    spans: tuple[np.ndarray, ...]  # one SPAN_DTYPE array per triangle

    @cached_property
    def span_count(self) -> int:
        return sum(len(s) for s in self.spans)

    @cached_property
    def pixels(self) -> int:
        """Pixels the spans cover (each once: the triangles share none)."""
        return int(sum(int(s["n"].sum()) for s in self.spans))

    def lengths(self) -> np.ndarray:
        return np.concatenate([s["n"] for s in self.spans]) if self.spans else \
            np.zeros(0, dtype=np.int32)


def frame(spec: SceneSpec, index: int, cam: Camera | None = None) -> Frame:
    cam = cam or camera(spec)
    spans = tuple(s for s in (triangle_spans(t, cam) for t in triangles(spec, cam, index))
                  if len(s))
    return Frame(index, spans)
