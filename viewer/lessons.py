"""Lecture presets to PNG for slides, and a gallery page: ``python -m viewer.lessons --out DIR``.

Every preset in ``assets/scenes`` (file-name order, which is lecture order)
is rendered off screen to

* ``NAME-software.png``: the software renderer, with the preset's shading;
* ``NAME-reference.png``: the pyvista (VTK) reference, with the preset's
  ``view.reference_model``;
* ``NAME-side-by-side.png``: the two, labelled, as the app's default view;
* ``NAME-triptych.png``: flat | Gouraud | Phong from one G-buffer, labelled,
  for presets whose ``view.mode`` is "triptych";

and a gallery page (``DIR/GALLERY.md``, or ``--gallery PATH``) lists each
preset with one image (the view it opens in: the triptych, the software
panel alone, or the side-by-side pair, which falls back to the software
panel under ``--no-reference``) and one sentence (the first of its
description). The page's ``## Lessons`` section is replaced in place when
the file exists, so the gallery can live in a document with other
sections.

Progress goes to stderr. Every preset is loaded before anything is written:
a bad preset, a bad option or an unwritable folder exits with status 2 and
one line on stderr, and no file is written. If VTK cannot render (no
off-screen context), the export stops with status 1 and one line that
suggests ``--no-reference``.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from .assets import SCENES
from .imageio import write_text

PROG = "python -m viewer.lessons"
SECTION = "## Lessons"
PANELS = ("software", "reference", "side-by-side", "triptych")
TRIPTYCH_MODELS = {"flat", "gouraud", "phong"}


class LessonsError(ValueError):
    """Bad input to the export: the message is the one line shown."""


class ReferenceRenderError(RuntimeError):
    """VTK could not render a reference image (not bad input: exit status 1)."""


@dataclass(frozen=True)
class Preset:
    """One lecture preset: its file and its loaded scene."""

    path: Path
    scene: object  # viewer.scene.Scene

    @property
    def name(self) -> str:
        return self.path.stem

    @property
    def title(self) -> str:
        return self.scene.config.title or self.name.replace("_", " ")

    @property
    def sentence(self) -> str:
        """The description's first sentence, as plain text (the gallery's caption)."""
        return first_sentence(self.scene.config.description) or self.title

    @property
    def gallery_panel(self) -> str:
        """The image that stands for the preset: the view it opens in."""
        mode = self.scene.config.view.mode.value
        if mode == "triptych":
            return "triptych"
        if mode == "software":
            return "software"
        return "side-by-side"


# ---------------------------------------------------------------- text
_MARKUP = re.compile(r"(\*\*|__|\*|`)")
_LINK = re.compile(r"\[([^\]]*)\]\([^)]*\)")


def plain(markdown: str) -> str:
    """Markdown emphasis, code marks and links reduced to their text, on one line."""
    text = _LINK.sub(r"\1", markdown)
    text = _MARKUP.sub("", text)
    return " ".join(text.split())


def first_sentence(markdown: str) -> str:
    """The first sentence of a Markdown description, as plain text.

    A sentence ends at ". ", "! " or "? " (or the end of the text); a colon
    or a period inside a number ("4.5") does not end it.
    """
    text = plain(markdown)
    m = re.search(r"(?<=[.!?])\s+(?=[A-Z(*])", text)
    return text[: m.start()] if m else text


# ------------------------------------------------------------- presets
def find_presets(folder: Path = SCENES, pattern: str = "*.toml") -> list[Path]:
    """The preset files in ``folder`` matching ``pattern``, in file-name order."""
    folder = Path(folder)
    if not folder.is_dir():
        raise LessonsError(f"--scenes {str(folder)!r}: no such folder")
    paths = sorted(p for p in folder.glob(pattern) if p.is_file())
    if not paths:
        raise LessonsError(f"--scenes {str(folder)!r}: no preset matches {pattern!r}")
    return paths


def load_presets(paths: list[Path], size: tuple[int, int] | None = None) -> list[Preset]:
    """Load (and validate) every preset; raises LessonsError naming the first bad one."""
    from .scene import SceneError, load_scene

    presets = []
    for path in paths:
        try:
            scene = load_scene(path)
            if size is not None:
                scene.update({"render": {"size": list(size)}})
        except SceneError as e:
            raise LessonsError(f"{path.name}: {e}") from None
        presets.append(Preset(path, scene))
    return presets


# ------------------------------------------------------------ rendering
def render_panels(preset: Preset, reference: bool = True) -> dict[str, object]:
    """The preset's images by panel name (uint8 arrays), as described in the module docstring.

    Each picture is the app's File > Export of that panel (one composer,
    :func:`viewer.analysis.panel.compose`); the images are rendered once
    and shared by the panels that show them.
    """
    from .analysis.panel import compose
    from .pictures import render_shots

    scene = preset.scene
    cfg = scene.config
    panels = ["software"]
    needs = {"software"}
    if cfg.view.mode.value == "triptych":
        panels.append("triptych")
        needs.add("triptych")
    shots = render_shots(scene, needs)
    if reference:
        try:
            ref = render_shots(scene, {"reference"})
        except Exception as e:  # VTK without an off-screen context, a driver error, ...
            why = " ".join(str(e).split()) or type(e).__name__
            raise ReferenceRenderError(
                f"{preset.path.name}: the VTK reference failed ({why})"
            ) from e
        shots.reference = ref.reference
        shots.labels["reference"] = ref.labels["reference"]
        panels[1:1] = ["reference", "side-by-side"]
    return {p: compose(p, shots, cfg.render.background) for p in panels}


# -------------------------------------------------------------- gallery
def gallery_section(entries: list[tuple[Preset, Path]], page: Path, command: str) -> str:
    """The ``## Lessons`` Markdown: per preset a heading, one image, one sentence."""
    lines = [
        SECTION,
        "",
        "The lecture presets of `assets/scenes`, in lecture order. Open one in the app with",
        "`python -m viewer assets/scenes/NAME.toml`; each explains in its Lesson panel what",
        "to look at and which control to move. Images regenerated with",
        f"`{command}`.",
        "",
    ]
    for k, (preset, image) in enumerate(entries, 1):
        link = Path(os.path.relpath(image, page.parent)).as_posix()
        lines += [
            f"### {k}. {preset.title}",
            "",
            f"![{preset.title}]({link})",
            "",
            f"{preset.sentence} (`{preset.path.name}`)",
            "",
        ]
    return "\n".join(lines).rstrip() + "\n"


def merge_section(existing: str | None, section: str) -> str:
    """``existing`` with its ``## Lessons`` section replaced by ``section`` (appended if absent).

    The section runs from its heading to the next level-2 heading (or the end).
    """
    if not existing:
        return "# Gallery\n\n" + section
    lines = existing.splitlines(keepends=True)
    start = next((i for i, s in enumerate(lines) if s.rstrip() == SECTION), None)
    if start is None:
        return existing.rstrip("\n") + "\n\n" + section
    end = next(
        (i for i in range(start + 1, len(lines)) if re.match(r"## (?!#)", lines[i])), len(lines)
    )
    after = "".join(lines[end:])
    return "".join(lines[:start]) + section + ("\n" + after if after else "")


# ----------------------------------------------------------------- main
def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--size {text!r}: must look like 480x360") from None
    return w, h


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, no usage block
        self.exit(2, f"{self.prog}: error: {message}\n")


DESCRIPTION = (
    "Render every lecture preset off screen to PNGs for slides (software, VTK reference, "
    "the two side by side, the triptych where the preset shows it) and write a gallery page."
)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description=DESCRIPTION)
    p.add_argument("--out", required=True, metavar="DIR", help="folder for the PNGs (created)")
    p.add_argument("--gallery", metavar="PAGE.md", help="the gallery page (default DIR/GALLERY.md)")
    p.add_argument("--scenes", metavar="DIR", default=str(SCENES), help="the presets' folder")
    p.add_argument("--pattern", default="*.toml", help="which presets (a glob, default *.toml)")
    p.add_argument(
        "--size", type=_size, metavar="WxH", help="every panel's size (default: each preset's)"
    )
    p.add_argument("--no-reference", action="store_true", help="skip VTK (no reference images)")
    p.add_argument(
        "--gallery-only", action="store_true", help="write only the image the gallery shows"
    )
    return p


def _prepare(args) -> tuple[list[Preset], Path, Path]:
    """Check every input before anything is written."""
    if args.size is not None:
        from .scene.schema import MAX_SIZE

        w, h = args.size
        if not (1 <= w <= MAX_SIZE and 1 <= h <= MAX_SIZE):
            raise LessonsError(f"--size {w}x{h}: width and height must be in [1, {MAX_SIZE}]")
    presets = load_presets(find_presets(Path(args.scenes), args.pattern), args.size)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise LessonsError(f"--out {str(out)!r}: exists and is not a folder")
    page = Path(args.gallery) if args.gallery else out / "GALLERY.md"
    if page.exists() and page.is_dir():
        raise LessonsError(f"--gallery {str(page)!r}: is a folder")
    if not page.parent.exists() and page.parent != out:
        raise LessonsError(f"--gallery {str(page)!r}: folder {str(page.parent)!r} does not exist")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise LessonsError(f"--out {str(out)!r}: cannot create it ({e.strerror or e})") from None
    return presets, out, page


def _command(args) -> str:
    parts = [PROG, "--out", Path(args.out).as_posix()]
    if args.gallery:
        parts += ["--gallery", Path(args.gallery).as_posix()]
    if args.pattern != "*.toml":
        parts += ["--pattern", f"'{args.pattern}'"]
    if args.size:
        parts += ["--size", f"{args.size[0]}x{args.size[1]}"]
    if args.gallery_only:
        parts.append("--gallery-only")
    return " ".join(parts)


def _export_preset(k: int, n: int, preset, out: Path, args) -> tuple:
    """Write one preset's pictures; (preset, the gallery's picture)."""
    from .imageio import write_png

    t0 = time.perf_counter()
    panels = render_panels(preset, reference=not args.no_reference)
    show = preset.gallery_panel if preset.gallery_panel in panels else "software"
    written = []
    for panel in PANELS:
        if panel in panels and (not args.gallery_only or panel == show):
            write_png(out / f"{preset.name}-{panel}.png", panels[panel])
            written.append(panel)
    seconds = time.perf_counter() - t0
    print(f"[{k:2d}/{n}] {preset.name}: {', '.join(written)} ({seconds:.2f} s)", file=sys.stderr)
    return preset, out / f"{preset.name}-{show}.png"


def run(args) -> int:
    from .startup import renderer_prepared

    presets, out, page = _prepare(args)
    t_all = time.perf_counter()
    entries = []
    # on a cold cache the kernels are compiled first, with progress on stderr (the
    # triptych draws all three models; a preset may use another)
    models = {p.scene.config.render.shading.value for p in presets}
    with renderer_prepared(("flat", "gouraud", "phong", *sorted(models - TRIPTYCH_MODELS)), PROG):
        for k, preset in enumerate(presets, 1):
            entries.append(_export_preset(k, len(presets), preset, out, args))
    existing = page.read_text(encoding="utf-8") if page.exists() else None
    write_text(page, merge_section(existing, gallery_section(entries, page, _command(args))))
    total = time.perf_counter() - t_all
    print(f"{PROG}: {len(presets)} presets in {total:.1f} s; gallery {page}", file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from .imageio import ExportError

    try:
        return run(args)
    except (LessonsError, ExportError) as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"{PROG}: error: {e.strerror or e}", file=sys.stderr)
        return 2
    except ReferenceRenderError as e:
        print(f"{PROG}: error: {e}; --no-reference skips it", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
