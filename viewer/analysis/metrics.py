r"""Difference images and error figures between two renderings (numpy only).

Two (H, W, 3) uint8 images ``a`` and ``b`` (ours and the reference, say)
are compared in 8-bit levels. Per pixel and channel, ``d = a - b``; then

- ``signed`` (H, W): the channel difference of largest magnitude, with its
  sign (a > b is positive), for a diverging colour map;
- ``absolute`` (H, W): :math:`\max_c |d_c|`, for a sequential colour map;
- over a set of pixels (all of them, or the interior), every colour
  *sample* (pixel x channel) counts once:

  .. math::

      \text{max} = \max |d|,\quad \text{mean} = \overline{|d|},\quad
      \text{RMSE} = \sqrt{\overline{d^2}},\quad
      \text{PSNR} = 10 \log_{10} \frac{255^2}{\overline{d^2}}\ \text{dB}

  (PSNR is infinite for identical images);
- coverage: the object masks of the two images, their XOR (pixels that are
  object in one image and background in the other), its count and its
  fraction of all pixels;
- the *interior*: pixels that are object in both images and not within one
  pixel (8-neighbourhood) of a silhouette in either, i.e. the 3x3 erosion
  of each mask, intersected. Differences along silhouettes are coverage
  questions (fill rule, vertex snapping), not shading ones, so the shading
  tolerances apply to the interior.

Masks: when not given, a pixel is *object* when its colour differs from the
background colour in any channel. Caveat: an object pixel whose shade
happens to equal the background (an unlit black surface on a black
background, say) counts as background, which also moves the silhouette and
the interior. Pass masks (e.g. from the G-buffer's triangle ids, or VTK's
depth buffer) where that can happen, or pick a background the object never
reaches.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PEAK = 255.0


# ---------------------------------------------------------------- masks
def _background_u8(background) -> np.ndarray:
    """(3,) int16 background colour in 8-bit levels.

    A uint8 (or other integer) array is taken as levels; anything else as
    colours in [0, 1] (the scene's convention), written as round(255 c).
    """
    bg = np.asarray(background)
    if bg.shape != (3,):
        raise ValueError(f"background = {background!r}: must be 3 numbers")
    if np.issubdtype(bg.dtype, np.integer):
        return bg.astype(np.int16)
    c = np.clip(bg.astype(np.float64), 0.0, 1.0)
    return np.floor(c * PEAK + 0.5).astype(np.int16)


def object_mask(image: np.ndarray, background=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(H, W) bool: pixels whose colour differs from ``background`` in any channel."""
    img = _check_image(image, "image")
    return np.any(img.astype(np.int16) != _background_u8(background), axis=-1)


def erode(mask: np.ndarray) -> np.ndarray:
    """(H, W) bool: pixels whose whole 3x3 neighbourhood is in ``mask``.

    Outside the image counts as the nearest border pixel, so an object cut
    by the frame has no silhouette along the frame.
    """
    m = np.pad(np.asarray(mask, dtype=bool), 1, mode="edge")
    h, w = mask.shape
    out = np.ones((h, w), dtype=bool)
    for dy in range(3):
        for dx in range(3):
            out &= m[dy : dy + h, dx : dx + w]
    return out


def silhouette_band(mask: np.ndarray) -> np.ndarray:
    """(H, W) bool: pixels within one pixel (8-neighbourhood) of a silhouette of ``mask``.

    A pixel is in the band when its 3x3 neighbourhood holds both object and
    background: object pixels on the rim and background pixels touching it.
    """
    m = np.asarray(mask, dtype=bool)
    return ~erode(m) & ~erode(~m)


def interior_mask(mask_a: np.ndarray, mask_b: np.ndarray) -> np.ndarray:
    """(H, W) bool: object in both, and not within one pixel of either silhouette."""
    return erode(mask_a) & erode(mask_b)


# ---------------------------------------------------------------- figures
@dataclass(frozen=True)
class Stats:
    """Error figures over a set of pixels, in 8-bit levels (every channel a sample)."""

    max: float
    mean: float
    rmse: float
    psnr: float  # dB; inf when the pixels agree exactly
    pixels: int  # how many pixels the figures are over

    def __str__(self) -> str:
        psnr = "inf" if np.isinf(self.psnr) else f"{self.psnr:.1f}"
        return (
            f"max {self.max:g}, mean {self.mean:.4f}, RMSE {self.rmse:.4f}, "
            f"PSNR {psnr} dB over {self.pixels} px"
        )


def stats(diff: np.ndarray, where: np.ndarray | None = None) -> Stats:
    """:class:`Stats` of a (H, W, 3) difference over the pixels ``where`` (all if None).

    An empty pixel set gives zeros (and an infinite PSNR): nothing differs.
    """
    d = np.asarray(diff, dtype=np.float64)
    sel = d.reshape(-1, d.shape[-1]) if where is None else d[np.asarray(where, dtype=bool)]
    if sel.size == 0:
        return Stats(0.0, 0.0, 0.0, float("inf"), 0)
    mse = float(np.mean(sel * sel))
    psnr = float("inf") if mse == 0.0 else float(10.0 * np.log10(PEAK * PEAK / mse))
    return Stats(float(np.max(np.abs(sel))), float(np.mean(np.abs(sel))), mse**0.5, psnr, len(sel))


@dataclass(frozen=True)
class Comparison:
    """Everything :func:`compare` measures; the arrays are read-only."""

    diff: np.ndarray  # (H, W, 3) float64: a - b per channel, 8-bit levels
    signed: np.ndarray  # (H, W) float64: the channel difference of largest magnitude
    absolute: np.ndarray  # (H, W) float64: max over channels of |a - b|
    mask_a: np.ndarray  # (H, W) bool: object pixels of a
    mask_b: np.ndarray  # (H, W) bool: object pixels of b
    coverage_xor: np.ndarray  # (H, W) bool: object in exactly one image
    interior: np.ndarray  # (H, W) bool: see :func:`interior_mask`
    overall: Stats  # over every pixel
    inside: Stats  # over the interior pixels

    @property
    def coverage_mismatch(self) -> int:
        """Pixels that are object in one image and background in the other."""
        return int(np.count_nonzero(self.coverage_xor))

    @property
    def coverage_fraction(self) -> float:
        """:attr:`coverage_mismatch` as a fraction of all pixels."""
        return self.coverage_mismatch / self.coverage_xor.size

    @property
    def coverage_fraction_of_object(self) -> float:
        """:attr:`coverage_mismatch` as a fraction of the union of both objects."""
        union = int(np.count_nonzero(self.mask_a | self.mask_b))
        return self.coverage_mismatch / union if union else 0.0

    def summary(self) -> str:
        """One line with the interior figures and the coverage agreement."""
        return (
            f"interior: {self.inside}; coverage XOR {self.coverage_mismatch} px "
            f"({100.0 * self.coverage_fraction:.3f}% of the image)"
        )


def _check_image(image: np.ndarray, name: str) -> np.ndarray:
    img = np.asarray(image)
    if img.ndim != 3 or img.shape[-1] != 3:
        raise ValueError(f"{name}: expected an (H, W, 3) image, got shape {img.shape}")
    return img


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def compare(
    a: np.ndarray,
    b: np.ndarray,
    mask_a: np.ndarray | None = None,
    mask_b: np.ndarray | None = None,
    background=(0.0, 0.0, 0.0),
) -> Comparison:
    """Compare two (H, W, 3) images (uint8, or floats in 8-bit levels).

    Parameters
    ----------
    a, b
        The images; ``signed`` is positive where ``a`` is brighter.
    mask_a, mask_b
        (H, W) bool object masks; None derives each from ``background``
        (see the module docstring for the caveat).
    background
        The background colour: in [0, 1] as in the scene, or a uint8 triple.
    """
    a = _check_image(a, "a")
    b = _check_image(b, "b")
    if a.shape != b.shape:
        raise ValueError(f"images differ in shape: {a.shape} and {b.shape}")
    ma = object_mask(a, background) if mask_a is None else np.asarray(mask_a, dtype=bool)
    mb = object_mask(b, background) if mask_b is None else np.asarray(mask_b, dtype=bool)
    for name, m in (("mask_a", ma), ("mask_b", mb)):
        if m.shape != a.shape[:2]:
            raise ValueError(f"{name}: expected shape {a.shape[:2]}, got {m.shape}")
    diff = a.astype(np.float64) - b.astype(np.float64)  # (H, W, 3)
    absd = np.abs(diff)
    pick = np.argmax(absd, axis=-1)[..., None]  # the channel that differs most
    signed = np.take_along_axis(diff, pick, axis=-1)[..., 0]
    interior = interior_mask(ma, mb)
    return Comparison(
        diff=_frozen(diff),
        signed=_frozen(signed),
        absolute=_frozen(absd.max(axis=-1)),
        mask_a=_frozen(ma.copy()),
        mask_b=_frozen(mb.copy()),
        coverage_xor=_frozen(ma ^ mb),
        interior=_frozen(interior),
        overall=stats(diff),
        inside=stats(diff, interior),
    )


# ------------------------------------------------------------ colour maps
# Control points (position in [0, 1], RGB 0..255), interpolated linearly.
# Diverging: blue for a < b, a light neutral grey at zero, red for a > b.
DIVERGING = (
    (0.0, (40, 60, 170)),
    (0.25, (110, 150, 230)),
    (0.5, (225, 225, 225)),
    (0.75, (235, 135, 100)),
    (1.0, (165, 20, 35)),
)
# Sequential: black at zero through purple, red and orange to pale yellow.
SEQUENTIAL = (
    (0.0, (0, 0, 0)),
    (0.25, (70, 20, 110)),
    (0.5, (185, 55, 85)),
    (0.75, (245, 140, 40)),
    (1.0, (250, 245, 170)),
)


def colormap(t: np.ndarray, stops=SEQUENTIAL) -> np.ndarray:
    """(..., 3) uint8 colours for ``t`` in [0, 1] (clipped) along the control ``stops``."""
    t = np.clip(np.asarray(t, dtype=np.float64), 0.0, 1.0)
    pos = np.array([p for p, _ in stops])
    rgb = np.array([c for _, c in stops], dtype=np.float64)
    out = np.stack([np.interp(t, pos, rgb[:, k]) for k in range(3)], axis=-1)
    return np.floor(out + 0.5).astype(np.uint8)


def _auto_vmax(diff: np.ndarray, vmax: float | None) -> float:
    if vmax is not None:
        if not vmax > 0:
            raise ValueError(f"vmax = {vmax!r}: must be > 0")
        return float(vmax)
    m = float(np.max(np.abs(diff))) if diff.size else 0.0
    return max(m, 1.0)  # identical images: a range of one level, not a division by zero


def heatmap(
    diff: np.ndarray,
    vmax: float | None = None,
    signed: bool | None = None,
    mask: np.ndarray | None = None,
    outside=(40, 40, 40),
) -> np.ndarray:
    """(H, W, 3) uint8 picture of a (H, W) difference image.

    Parameters
    ----------
    diff
        ``Comparison.signed`` or ``Comparison.absolute`` (8-bit levels).
    vmax
        The magnitude drawn at the ends of the map; None = max |diff|
        (at least 1). Larger differences saturate.
    signed
        True: diverging map over [-vmax, vmax], zero in the middle (neutral
        grey). False: sequential map over [0, vmax], zero black. None: signed
        when ``diff`` has a negative value.
    mask
        Optional (H, W) bool: pixels outside it are drawn ``outside``
        (e.g. the background of both images).
    """
    d = np.asarray(diff, dtype=np.float64)
    if d.ndim != 2:
        raise ValueError(f"diff: expected an (H, W) array, got shape {d.shape}")
    if signed is None:
        signed = bool(d.size and d.min() < 0.0)
    v = _auto_vmax(d, vmax)
    if signed:
        img = colormap(0.5 + 0.5 * d / v, DIVERGING)
    else:
        img = colormap(d / v, SEQUENTIAL)
    if mask is not None:
        img[~np.asarray(mask, dtype=bool)] = np.asarray(outside, dtype=np.uint8)
    return img


@dataclass(frozen=True)
class Legend:
    """A colour bar and its numbers, for the GUI (or a figure) to draw with text."""

    strip: np.ndarray  # (height, width, 3) uint8, left = vmin, right = vmax
    vmin: float
    vmax: float
    ticks: tuple[tuple[float, str], ...]  # (position in [0, 1] along the strip, label)
    title: str


def legend(
    vmax: float, signed: bool, width: int = 256, height: int = 12, n_ticks: int = 5
) -> Legend:
    """The colour bar that matches :func:`heatmap` with the same ``vmax`` and ``signed``."""
    if not vmax > 0:
        raise ValueError(f"vmax = {vmax!r}: must be > 0")
    t = (np.arange(width) + 0.5) / width
    row = colormap(t, DIVERGING if signed else SEQUENTIAL)
    strip = np.ascontiguousarray(np.broadcast_to(row, (height, width, 3)))
    vmin = -float(vmax) if signed else 0.0
    values = np.linspace(vmin, float(vmax), n_ticks)
    ticks = tuple(
        (float((v - vmin) / (vmax - vmin)), f"{v:+.3g}" if signed and v else f"{v:.3g}")
        for v in values
    )
    title = "a - b (8-bit levels)" if signed else "|a - b| (8-bit levels)"
    return Legend(_frozen(strip), vmin, float(vmax), ticks, title)
