"""The scene model: schema, validation, meshes and sources. No Qt, no VTK at import."""

from .scene import Scene, load_scene
from .schema import (
    Illumination,
    LightKind,
    NormalMatrix,
    NormalsMode,
    NormalWeighting,
    ObjectConfig,
    Projection,
    SceneConfig,
    SceneError,
    Shading,
)

__all__ = [
    "Illumination",
    "LightKind",
    "NormalMatrix",
    "NormalWeighting",
    "NormalsMode",
    "ObjectConfig",
    "Projection",
    "Scene",
    "SceneConfig",
    "SceneError",
    "Shading",
    "load_scene",
]
