"""The float reference of the article's simplified lighting (section 7), and the specular
term both it and `pentsim.render.lighting` use.

    output = (Ka + Kds * effected) * Texture_Color,     effected = Specular * frac

* Specular is "(N_i dot L)^n evaluated at the vertices of the object and interpolated
  inside the polygon": the image is two triangles, (0,0)-(W,0)-(0,H) and
  (W,0)-(W,H)-(0,H); the vertex normals are those of a low bump centred at 30% of the
  width and height, N ~ (-k (x - 0.3), -k (y - 0.3), 1) in units of the image size, the
  light is L = (0, 0, 1), n = 4; inside a triangle the term is interpolated with the
  pixel's barycentric weights (a, b, c).
* Effect #1: frac = Texture_Color / 512 - floor(Texture_Color / 512), of the 16-bit colour.
* Effect #2: frac = turb / 64 - floor(turb / 64), of the turbulence in its Q8 units (the
  article's "8-9 bit turbulence value").

Here every quantity is a real and the result is rounded to the nearest code, clamped to
the channel's range; `pentsim.render.lighting` is the fixed-point version.
"""

from __future__ import annotations

import numpy as np

KA = 0.6
KDS = 1.2
SPEC_EXPONENT = 4
BUMP_CENTRE = (0.3, 0.3)
BUMP_SLOPE = 1.2
EFFECTS = (1, 2)
COLOUR_PERIOD = 512  # effect #1
TURB_PERIOD = 64  # effect #2


def vertex_specular(x: float, y: float) -> float:
    """(N . L)^n at a vertex (x, y in units of the image size)."""
    nx = -BUMP_SLOPE * (x - BUMP_CENTRE[0])
    ny = -BUMP_SLOPE * (y - BUMP_CENTRE[1])
    return float((1.0 / np.sqrt(nx * nx + ny * ny + 1.0)) ** SPEC_EXPONENT)


def specular(width: int, height: int) -> np.ndarray:
    """The interpolated specular term at each pixel centre, (height, width) floats."""
    y, x = np.mgrid[0:height, 0:width]
    s = (x + 0.5) / width
    t = (y + 0.5) / height
    c00, c10 = vertex_specular(0, 0), vertex_specular(1, 0)
    c01, c11 = vertex_specular(0, 1), vertex_specular(1, 1)
    upper = s + t <= 1.0  # triangle (0,0)-(1,0)-(0,1): weights 1-s-t, s, t
    first = (1 - s - t) * c00 + s * c10 + t * c01
    # triangle (1,0)-(1,1)-(0,1): weights 1-t, s+t-1, 1-s
    second = (1 - t) * c10 + (s + t - 1) * c11 + (1 - s) * c01
    return np.where(upper, first, second)


def fraction(effect: int, colour: np.ndarray, turbulence: np.ndarray) -> np.ndarray:
    """frac of effect #1 (colour / 512) or #2 (turbulence / 64), in [0, 1)."""
    if effect == 1:
        x = np.asarray(colour, dtype=np.float64) / COLOUR_PERIOD
    else:
        x = np.asarray(turbulence, dtype=np.float64) / TURB_PERIOD
    return x - np.floor(x)


def light(codes: np.ndarray, frac: np.ndarray, spec: np.ndarray,
          code_max: np.ndarray) -> np.ndarray:
    """(Ka + Kds * spec * frac) * code per channel, rounded and clamped: (..., 3) codes."""
    factor = KA + KDS * spec * frac
    lit = np.rint(np.asarray(codes, dtype=np.float64) * factor[..., None])
    return np.clip(lit, 0, code_max).astype(np.int64)
