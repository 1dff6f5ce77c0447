"""Command line: ``python -m viewer [SCENE.toml | MESHFILE] [--screenshot OUT.png ...]``.

Without ``--screenshot`` it opens the app. With it, nothing is shown: the
requested panel is rendered off screen and written to OUT.png. Exit status
is 0 on success and 2 on bad input, with one line on stderr that says what
is wrong, and no output file written.
"""

from __future__ import annotations

import argparse
import sys

PANELS = ("software", "reference", "diff", "side-by-side", "triptych")  # analysis.panel.PANELS


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, no usage block
        self.exit(2, f"{self.prog}: error: {message}\n")


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--size {text!r}: must look like 640x480") from None
    return w, h


DESCRIPTION = (
    "Shading Viewer: flat, Gouraud and Phong shading by a software renderer, beside a VTK "
    "reference. Opens the app on SCENE, or with --screenshot renders it off screen to a PNG."
)
EPILOG = (
    "Without SCENE the app reopens the last session's scene, and --screenshot renders the "
    "default scene. Exit status: 0 on success; 2 on bad input, with one line on stderr and no "
    "file written. The first start on a computer compiles the renderer (numba) and says so; "
    "later starts load it from the cache."
)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m viewer", description=DESCRIPTION, epilog=EPILOG)
    p.add_argument(
        "scene",
        nargs="?",
        help="a scene (.toml) or a mesh file (OBJ, PLY, STL, VTK, VTP, VTU, glTF, 3DS)",
    )
    p.add_argument("--screenshot", metavar="OUT.png", help="render to OUT.png, show no window")
    p.add_argument(
        "--panel",
        choices=PANELS,
        default="software",
        help="what --screenshot renders: the software renderer (default), the VTK reference, "
        "their signed difference, both side by side, or flat, Gouraud and Phong side by side",
    )
    p.add_argument(
        "--shading", choices=("flat", "gouraud", "phong", "hybrid", "fast-phong"),
        help="the shading model (default: the scene's)",
    )  # fmt: skip
    p.add_argument(
        "--size", type=_size, metavar="WxH", help="the image size in pixels (default: the scene's)"
    )
    p.add_argument(
        "--reference-model",
        choices=("phong", "flat", "vtk-gouraud", "true-gouraud"),
        help="how VTK draws the reference panel (default: the one that matches the shading)",
    )
    p.add_argument(
        "--bench-drag",
        action="store_true",
        help="open the window, run a scripted light drag and orbit, print frames per second "
        "(at the 60 Hz cadence, then uncapped)",
    )
    p.add_argument(
        "--bench-launch",
        action="store_true",
        help="open the app, print the seconds from process start to the first-start "
        "progress indicator (cold cache only) and to the first frame painted, then quit",
    )
    return p


def export(scene, out: str, panel: str, reference_model: str | None = None) -> None:
    """Render ``panel`` of ``scene`` and write it to ``out`` (atomically).

    The picture is the app's File > Export of the same panel
    (:func:`viewer.pictures.export_picture`): ``side-by-side`` and
    ``triptych`` label each view as the app does; ``diff`` is the signed
    difference heat map (software - VTK) on the fixed default scale, with
    its colour bar and figures.
    """
    from .imageio import write_png
    from .pictures import export_picture

    write_png(out, export_picture(scene, panel, reference_model))


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from .render.memory import keep_freed_buffers

    keep_freed_buffers()  # the app's frame buffers: reused pages, not fresh ones (memory.py)
    if args.bench_drag:
        from .qt.bench import main as bench_drag

        size = ["--size", "x".join(map(str, args.size))] if args.size else []
        return bench_drag([*([args.scene] if args.scene else []), *size, "--capacity"])
    from .imageio import ExportError
    from .scene.schema import SceneError

    try:
        override: dict = {}
        if args.shading:
            override["shading"] = args.shading
        if args.size:
            override["size"] = list(args.size)
        if args.screenshot is None:
            from .qt.app import run_app

            # the app opens the file itself, as File > Open: a dialog (and status 2)
            # for bad input over the last session's scene, decimation offered if large
            return run_app(None, args.scene, override, bench_launch=args.bench_launch)
        from .scene.opening import scene_from_argument

        scene = scene_from_argument(args.scene)
        if override:
            scene.update({"render": override})
        from .startup import renderer_prepared

        # on a cold cache the software renderer is compiled first, with progress on stderr
        models = {"reference": [], "triptych": ["flat", "gouraud", "phong"]}.get(
            args.panel, [scene.config.render.shading.value]
        )
        with renderer_prepared(models):
            export(scene, args.screenshot, args.panel, args.reference_model)
    except (SceneError, ExportError) as e:
        print(f"python -m viewer: error: {e}", file=sys.stderr)
        return 2
    except MemoryError:
        print("python -m viewer: error: not enough memory for this image size", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
