"""``--help`` of every command: each option says what it does, in plain text."""

import argparse
import re
import subprocess
import sys

import pytest

from viewer import bench, lessons
from viewer.__main__ import build_parser as viewer_parser


def drag_parser():
    """The drag benchmark's parser (it builds it inside main, with Qt already imported)."""
    from viewer.qt import bench as drag

    made = []
    real = argparse.ArgumentParser.parse_args

    def capture(self, *args, **kwargs):
        made.append(self)
        raise SystemExit(0)

    argparse.ArgumentParser.parse_args = capture
    try:
        drag.main([])
    except SystemExit:
        pass
    finally:
        argparse.ArgumentParser.parse_args = real
    return made[0]


PARSERS = {
    "python -m viewer": viewer_parser,
    "python -m viewer.bench": bench.build_parser,
    "python -m viewer.lessons": lessons.build_parser,
    "python -m viewer.qt.bench": drag_parser,
}
# reStructuredText that reads badly on a terminal: ``literals``, :roles:, *emphasis*
MARKUP = re.compile(r"``|:\w+:`|(?<!\w)\*\w")


@pytest.mark.parametrize("prog", PARSERS)
def test_every_option_has_a_help_line(prog):
    parser = PARSERS[prog]()
    assert parser.prog == prog
    actions = [a for a in parser._actions if a.help is not argparse.SUPPRESS]
    assert len(actions) == len(parser._actions) >= 4
    for action in actions:
        name = action.option_strings[-1] if action.option_strings else action.dest
        assert action.help and len(action.help.split()) >= 3, f"{prog} {name}: no help"


@pytest.mark.parametrize("prog", PARSERS)
def test_the_description_is_plain_text(prog):
    parser = PARSERS[prog]()
    for text in (parser.description, parser.epilog or ""):
        assert not MARKUP.search(text), text
    assert len(parser.description.split()) >= 8
    for action in parser._actions:
        assert not MARKUP.search(action.help), action.help


def test_the_help_prints_every_option_with_its_line():
    out = subprocess.run(
        [sys.executable, "-m", "viewer", "--help"], capture_output=True, text=True, check=True
    ).stdout
    assert out.startswith("usage: python -m viewer")
    for option in ("--screenshot", "--panel", "--shading", "--size", "--reference-model"):
        (line,) = [ln for ln in out.splitlines() if ln.strip().startswith(option)]
        # the option's own line, or the one under it, carries words after the metavar
        following = out.splitlines()[out.splitlines().index(line) + 1]
        assert len((line + following).split()) >= 5, line
    assert "``" not in out
