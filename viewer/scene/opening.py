"""What a path on the command line opens: a scene file, or a mesh file framed by the camera.

One definition for ``python -m viewer`` and the drag benchmark
(``python -m viewer.qt.bench``), which both take a ``SCENE`` argument.
"""

from __future__ import annotations

from pathlib import Path

from .scene import Scene, load_scene
from .schema import SceneError

#: the file suffixes read as a scene (anything else is read as a mesh)
SCENE_SUFFIXES = (".toml",)


def scene_from_argument(arg: str | None) -> Scene:
    """A Scene from a .toml scene file, a mesh file (framed by the camera), or the default.

    Raises
    ------
    SceneError
        The file does not exist or cannot be read as a scene or mesh.
    """
    from .camera import frame_camera
    from .sources import load_mesh

    if arg is None:
        return Scene()
    path = Path(arg)
    if path.suffix.lower() in SCENE_SUFFIXES:
        return load_scene(path)
    if not path.exists():
        raise SceneError(f"{arg!r}: no such scene or mesh file")
    scene = Scene({"mesh": {"source": str(path.resolve())}})
    mesh = load_mesh(scene.config.mesh, scene.base_dir)
    scene.update({"camera": frame_camera(mesh.positions, scene.config.camera, mesh.triangles)})
    return scene
