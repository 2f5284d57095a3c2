"""Procedural ground textures: asphalt variants, marking wear and grass (brightness factors).

Each texture is a 64×64 float32 array of brightness factors around 1, tiled over the ground in
Frenet coordinates at :data:`TEXEL_M` metres per texel. They are generated once from a fixed
seed, so every run draws the same textures.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

N_ASPHALT = 32
TEX_SIZE = 64  # texels per side (power of two: indices wrap with ``& (TEX_SIZE - 1)``)
TEXEL_M = 0.25  # metres per texel along s and d
_SEED = 20150  # fixed: textures are part of the simulator, not of a run


def _wrap_blur(img: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur with wrap-around borders (blur a 3×3 tiling, keep the middle)."""
    h, w = img.shape[:2]
    big = cv2.GaussianBlur(np.tile(img, (3, 3)), (0, 0), sigma)
    return big[h:2 * h, w:2 * w]


def _blurred_noise(rng: np.random.Generator, sigma: float) -> np.ndarray:
    """Tileable zero-mean unit-std noise blurred with ``sigma`` texels (wrap-around borders)."""
    noise = rng.standard_normal((TEX_SIZE, TEX_SIZE)).astype(np.float32)
    if sigma > 0:
        noise = _wrap_blur(noise, sigma)
    return (noise - noise.mean()) / (noise.std() + 1e-6)


@lru_cache(maxsize=1)
def asphalt_textures() -> np.ndarray:
    """N_ASPHALT×64×64 float32 brightness factors: grain, blotches, cracks, patches, ruts."""
    rng = np.random.default_rng(_SEED)
    out = np.empty((N_ASPHALT, TEX_SIZE, TEX_SIZE), np.float32)
    for i in range(N_ASPHALT):  # one texture per iteration
        grain = _blurred_noise(rng, 0.0) * rng.uniform(0.02, 0.08)
        blotch = _blurred_noise(rng, rng.uniform(2.0, 8.0)) * rng.uniform(0.0, 0.12)
        tex = 1.0 + grain + blotch
        kind = i % 4
        if kind == 1:  # cracks: thin dark random-walk polylines
            img = np.zeros((TEX_SIZE, TEX_SIZE), np.float32)
            for _ in range(int(rng.integers(2, 6))):
                pts = np.cumsum(rng.normal(0, 4, (8, 2)), axis=0) + rng.uniform(0, TEX_SIZE, 2)
                cv2.polylines(img, [np.round(pts).astype(np.int32) % TEX_SIZE], False, 1.0, 1)
            tex -= img * rng.uniform(0.15, 0.35)
        elif kind == 2:  # repaired patches: darker or lighter rectangles
            for _ in range(int(rng.integers(1, 4))):
                x0, y0 = rng.integers(0, TEX_SIZE - 8, 2)
                w, h = rng.integers(6, 30, 2)
                tex[y0:y0 + h, x0:x0 + w] *= rng.uniform(0.8, 1.15)
        elif kind == 3:  # longitudinal streaks along s (axis 0 is s)
            streak = _wrap_blur(np.repeat(rng.standard_normal((1, TEX_SIZE)).astype(np.float32), 4, axis=0), 1.5)[:1]
            tex += np.repeat(streak, TEX_SIZE, axis=0) * rng.uniform(0.02, 0.08)
        out[i] = np.clip(tex, 0.55, 1.45)
    return out


@lru_cache(maxsize=1)
def wear_texture() -> np.ndarray:
    """64×64 float32 in [0, 1]: a marking texel is worn off where this is below the road's wear."""
    rng = np.random.default_rng(_SEED + 1)
    n = _blurred_noise(rng, 1.2)
    ranks = n.ravel().argsort().argsort().reshape(n.shape)
    return (ranks / (n.size - 1)).astype(np.float32)


@lru_cache(maxsize=1)
def grass_texture() -> np.ndarray:
    """64×64 float32 brightness factors for grass and gravel."""
    rng = np.random.default_rng(_SEED + 2)
    return np.clip(1.0 + 0.12 * _blurred_noise(rng, 0.7) + 0.1 * _blurred_noise(rng, 5.0), 0.6, 1.4).astype(np.float32)
