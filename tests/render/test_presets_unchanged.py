"""Every preset draws exactly as it did before scenes of several objects existed.

``tests/data/presets/hashes.json`` holds the SHA-256 (first 16 hex digits) of
each preset's software image, at 96 x 72, in each shading model, taken from
``main`` before ``[[objects]]`` was added. Phong is drawn three times (it
interpolates, keeps, then reuses each pixel's P and N), and every time the
bytes must match. A change that is meant to alter a preset's pixels writes the
file again (``python tests/render/test_presets_unchanged.py --write``) and
says why in its commit message.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import pytest

from viewer.assets import ASSETS
from viewer.render.pipeline import Renderer
from viewer.scene import load_scene

HASHES = Path(__file__).resolve().parents[1] / "data" / "presets" / "hashes.json"
SCENES = ASSETS / "scenes"
# the presets that existed before [[objects]]: the ones the file has digests of
BEFORE = sorted({k.split(":")[0] for k in json.loads(HASHES.read_text())})
SIZE = [96, 72]
MODELS = ("flat", "gouraud", "phong")


def digest(image) -> str:
    return hashlib.sha256(image.tobytes()).hexdigest()[:16]


def preset_digests(path: Path) -> dict[str, list[str]]:
    """model -> the digests of its renders (Phong three times: interpolate, keep, reuse)."""
    scene = load_scene(path)
    scene.update({"render": {"size": SIZE}})
    r = Renderer(scene)
    out: dict[str, list[str]] = {}
    for model in MODELS:
        out[model] = [digest(r.render(model)) for _ in range(3 if model == "phong" else 1)]
    return out


@pytest.mark.parametrize("name", BEFORE)
def test_preset_draws_exactly_as_before(name):
    expected = json.loads(HASHES.read_text())
    for model, got in preset_digests(SCENES / name).items():
        want = expected[f"{name}:{model}"]
        assert got == [want] * len(got), f"{name} in {model} no longer draws as before"


def test_the_seventeen_lecture_presets_are_all_checked():
    assert len(BEFORE) == 17 and all((SCENES / n).is_file() for n in BEFORE)


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    table = {f"{n}:{m}": d[0] for n in BEFORE for m, d in preset_digests(SCENES / n).items()}
    HASHES.write_text(json.dumps(table, indent=1, sort_keys=True) + "\n")
