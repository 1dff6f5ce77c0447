"""The status bar's triangle counts name the hidden faces the renderer skipped."""

from tests.conftest import make_scene
from viewer.qt.statusbar import counts_text
from viewer.render.pipeline import Renderer


def test_counts_name_the_hidden_faces_of_a_solid():
    r = Renderer(make_scene(mesh={"resolution": 16}, render={"size": [48, 40]}))
    r.render()
    hidden = r.stats["triangles_culled_hidden"]
    assert hidden > 0
    text = counts_text(r.stats)
    assert f"{hidden:,} hidden" in text and f"{r.stats['triangles']:,} tris" in text


def test_counts_of_an_open_surface_say_nothing_of_hidden_faces():
    r = Renderer(make_scene(mesh={"source": "plane"}, render={"size": [48, 40]}))
    r.render()
    assert "hidden" not in counts_text(r.stats)
