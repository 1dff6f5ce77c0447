"""Run ``python -m viewer ARG --screenshot OUT`` for many ARGs in one interpreter.

Usage: ``python tests/stress/_corpus_runner.py JOBS.json`` where JOBS.json is a
list of ``[argument, output_png]``. Prints one JSON list of
``{"arg", "status", "stdout", "stderr"}``: the exit status ``python -m viewer``
would have returned and everything written to file descriptors 1 and 2
(VTK's C++ messages included), for each job.

Each job re-runs ``viewer/__main__.py`` as ``__main__`` (``runpy``), exactly
what ``python -m viewer`` does after the interpreter has started; starting one
interpreter per corpus file would cost a second each (the imports).
"""

from __future__ import annotations

import json
import os
import runpy
import sys
import tempfile


def run(arg: str, out: str) -> dict:
    with tempfile.TemporaryFile() as err, tempfile.TemporaryFile() as std:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = os.dup(1), os.dup(2)
        os.dup2(std.fileno(), 1)
        os.dup2(err.fileno(), 2)
        try:
            sys.argv = ["viewer", arg, "--screenshot", out]
            try:
                runpy.run_module("viewer", run_name="__main__", alter_sys=True)
                status = 0
            except SystemExit as e:
                status = e.code if isinstance(e.code, int) else 1
            except BaseException as e:  # a crash the contract forbids: report it
                status = f"uncaught {type(e).__name__}: {e}"
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
        std.seek(0)
        err.seek(0)
        return {
            "arg": arg,
            "status": status,
            "stdout": std.read().decode("utf-8", "replace"),
            "stderr": err.read().decode("utf-8", "replace"),
        }


def main() -> None:
    with open(sys.argv[1], encoding="utf-8") as f:
        jobs = json.load(f)
    results = [run(arg, out) for arg, out in jobs]
    sys.stdout.write(json.dumps(results))


if __name__ == "__main__":
    main()
