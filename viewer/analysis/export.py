"""CSV export of profiles, stimuli and pixel inspections, written atomically.

Each file is written to a temporary file in the target folder and renamed
into place (``os.replace``), like :func:`viewer.imageio.write_png`, so a
failed or interrupted export never leaves a truncated file; failures raise
:class:`viewer.imageio.ExportError` with one line that names the path.

Numbers are written with ``%.6g`` (8-bit levels keep 4 decimals, unit
vectors 6 significant digits); a missing value (NaN, or no edge) is an
empty field. Optional leading ``# key: value`` lines record what is needed
to reproduce the file (the line, the lateral-inhibition parameters); read
them with e.g. ``pandas.read_csv(path, comment="#")``. The plot PNG is
exported by the GUI.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from ..imageio import write_text
from .inspector import Inspection
from .machband import Stimulus
from .perception import DEFAULT, LateralInhibition
from .profile import Profile


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, bool | np.bool_):
        return "1" if v else "0"
    if isinstance(v, int | np.integer):
        return str(int(v))
    x = float(v)
    return "" if np.isnan(x) else f"{x:.6g}"


def write_table(
    path: str | Path,
    header: Sequence[str],
    rows: Iterable[Sequence],
    comments: Iterable[str] = (),
) -> Path:
    """A CSV file: ``# comment`` lines, the header, then the rows (values via ``%.6g``)."""
    buf = io.StringIO()
    for c in comments:
        buf.write(f"# {c}\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([_fmt(v) for v in r])
    return write_text(path, buf.getvalue())


def write_columns(
    path: str | Path, columns: Mapping[str, np.ndarray], comments: Iterable[str] = ()
) -> Path:
    """A CSV file of equal-length columns, one row per index."""
    names = list(columns)
    cols = [np.asarray(columns[k]) for k in names]
    n = {c.shape[0] for c in cols}
    if len(n) > 1:
        sizes = ", ".join(f"{k}: {c.shape[0]}" for k, c in zip(names, cols, strict=True))
        raise ValueError(f"write_columns: columns differ in length ({sizes})")
    rows = zip(*(c.tolist() for c in cols), strict=True) if cols else iter(())
    return write_table(path, names, rows, comments)


def profile_columns(profile: Profile) -> dict[str, np.ndarray]:
    """The columns :func:`write_profile_csv` writes, in order (the current model first).

    Per sample: ``sample, distance, x, y, col, row, covered, triangle,
    source_triangle``, then ``edge_distance`` and ``edge_kind`` on the
    first sample after each edge crossing (empty elsewhere), then per model
    ``m``: ``m_r, m_g, m_b`` (rendered, 8-bit), ``m_luminance``,
    ``m_exact_luminance``, ``m_derivative`` (levels per pixel),
    ``m_perceived``, and ``m_edge_value_jump`` / ``m_edge_slope_break`` on
    the edge rows.
    """
    p = profile
    n = p.n
    e = p.edges
    edge_d = np.full(n, np.nan)
    edge_kind = np.full(n, "", dtype=object)
    edge_d[e.index] = e.distance
    edge_kind[e.index] = e.kind
    cols: dict[str, np.ndarray] = {
        "sample": np.arange(n),
        "distance": p.distance,
        "x": p.x,
        "y": p.y,
        "col": p.col,
        "row": p.row,
        "covered": p.covered,
        "triangle": p.triangle,
        "source_triangle": p.source,
        "edge_distance": edge_d,
        "edge_kind": edge_kind,
    }
    order = [p.shading, *[m for m in p.curves if m is not p.shading]]
    for m in order:
        c = p.curves[m]
        k = m.value
        for i, ch in enumerate("rgb"):
            cols[f"{k}_{ch}"] = c.rgb[:, i]
        cols[f"{k}_luminance"] = c.luminance
        cols[f"{k}_exact_luminance"] = c.exact_luminance
        cols[f"{k}_derivative"] = c.derivative
        cols[f"{k}_perceived"] = c.perceived
        for name in ("edge_value_jump", "edge_slope_break"):
            v = np.full(n, np.nan)
            v[e.index] = getattr(c, name)
            cols[f"{k}_{name}"] = v
    return cols


def write_profile_csv(path: str | Path, profile: Profile, comments: bool = True) -> Path:
    """One row per sample, columns per curve (see :func:`profile_columns`)."""
    p = profile
    notes = (
        [
            f"profile from ({p.p0[0]:g}, {p.p0[1]:g}) to ({p.p1[0]:g}, {p.p1[1]:g}) px "
            f"on a {p.size[0]}x{p.size[1]} image, {p.n} samples every {p.step:.6g} px",
            f"current model: {p.shading.value}; luminance = Rec. 709 of the 8-bit values",
            f"perceived: {p.model.describe()}",
        ]
        if comments
        else []
    )
    return write_columns(path, profile_columns(p), notes)


def write_stimulus_csv(
    path: str | Path,
    stimulus: Stimulus,
    model: LateralInhibition = DEFAULT,
    comments: bool = True,
) -> Path:
    """A Mach-band stimulus's row: ``x, luminance, perceived`` (pixels, 8-bit levels)."""
    s = stimulus
    notes = [f"{s.name}: {s.description}", f"perceived: {model.describe()}"] if comments else []
    return write_columns(
        path,
        {"x": s.distance, "luminance": s.luminance, "perceived": model(s.luminance)},
        notes,
    )


def write_inspection_csv(path: str | Path, inspection: Inspection, digits: int = 6) -> Path:
    """``group, quantity, value`` rows, as :meth:`Inspection.as_rows` gives them."""
    return write_table(path, ("group", "quantity", "value"), inspection.as_rows(digits))
