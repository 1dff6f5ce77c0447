"""Files written for the user (PNG, CSV, TOML), with nothing partial left behind,
and captions for exported images.

Every export is written to a temporary file in the target folder and renamed
into place (:func:`atomic_write`), so a failed or interrupted export never
leaves a truncated file.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np


class ExportError(OSError):
    """An image could not be written; the message says where and why."""


def atomic_write(path: str | Path, write: Callable[[Path], object]) -> Path:
    """Write a file through ``write(tmp)``, then rename ``tmp`` onto ``path``.

    ``tmp`` is a fresh file in the target folder (so the rename is atomic);
    if ``write`` fails, it is removed and ``path`` is untouched. Failures to
    write raise :class:`ExportError` with one line that names the path.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise ExportError(f"export path {str(path)!r}: folder {str(folder)!r} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=".export-", suffix=path.suffix or ".tmp", dir=folder)
        os.close(fd)
    except OSError as e:
        raise ExportError(f"export path {str(path)!r}: cannot write there ({e.strerror})") from None
    try:
        write(Path(tmp))
        # mkstemp makes the file private (0600); an export is an ordinary file, as open()
        # would make it: 0666 less the umask (read once: os.umask sets as it reads)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, path)
    except BaseException as e:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(e, OSError) and not isinstance(e, ExportError):
            raise ExportError(f"export path {str(path)!r}: {e.strerror or e}") from None
        raise
    return path


def write_png(path: str | Path, image: np.ndarray) -> Path:
    """Write an (H, W, 3) or (H, W, 4) uint8 image atomically; return the path."""
    from PIL import Image

    img = np.ascontiguousarray(image, dtype=np.uint8)
    return atomic_write(path, lambda tmp: Image.fromarray(img).save(tmp, format="PNG"))


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8, newlines as given) atomically; return the path."""
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8", newline=""))


def text_font(scale: int = 1):
    """The exports' font: Pillow's own sans at 12 px times ``scale``."""
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=12 * scale)
    except TypeError:  # Pillow < 10.1 has one bitmap size only
        return ImageFont.load_default()


def wrap_text(text: str, font, width: float) -> list[str]:
    """``text`` broken into lines no wider than ``width`` pixels, between words.

    A label's parts are joined by " · ": a line breaks at a separator
    (which is then dropped) rather than inside a part. A single word wider than ``width`` stays
    whole on its own line (it is never cut).
    """
    words = text.split(" ")
    lines: list[str] = []
    line = ""
    for word in words:
        trial = f"{line} {word}" if line else word
        if line and font.getlength(trial) > width:
            lines.append(line.removesuffix(" ·"))  # a separator neither ends nor starts a line
            line = "" if word == "·" else word
        else:
            line = trial
    if line:
        lines.append(line)
    return lines or [""]


def caption(image: np.ndarray, text: str, scale: int = 1) -> np.ndarray:
    """A copy of ``image`` with ``text`` in a dark band along its top edge.

    Text wider than the image wraps between words (see :func:`wrap_text`).
    """
    from PIL import Image, ImageDraw

    pil = Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8))
    font = text_font(scale)
    draw = ImageDraw.Draw(pil, "RGBA")
    pad = 4 * scale
    lines = wrap_text(text, font, pil.width - 2 * pad)
    step = getattr(font, "size", 11) + 3 * scale
    widest = max(font.getlength(ln) for ln in lines)
    draw.rectangle(
        (0, 0, widest + 2 * pad, 2 * pad + step * len(lines) - 3 * scale), fill=(0, 0, 0, 170)
    )
    for k, ln in enumerate(lines):
        draw.text((pad, pad + k * step), ln, fill=(255, 255, 255, 255), font=font)
    return np.asarray(pil)


def side_by_side(images: list[np.ndarray], gap: int = 4, fill: int = 64) -> np.ndarray:
    """Images of one height joined left to right with a thin separator."""
    h = max(i.shape[0] for i in images)
    parts = []
    for k, im in enumerate(images):
        if k:
            parts.append(np.full((h, gap, 3), fill, np.uint8))
        pad = np.zeros((h, im.shape[1], 3), np.uint8)
        pad[: im.shape[0]] = im[..., :3]
        parts.append(pad)
    return np.concatenate(parts, axis=1)
