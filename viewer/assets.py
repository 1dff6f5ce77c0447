"""Where the shipped data lives: ``assets/`` beside the package (editable install)."""

from pathlib import Path

ASSETS = Path(__file__).resolve().parent.parent / "assets"
SCENES = ASSETS / "scenes"
MESHES = ASSETS / "meshes"
