"""What every figure shares: reading and checking its input table, the house style, and atomic saving.

Why one place: the figures are what users read, so they must look alike (fonts, colours, sizes) and fail
alike. A figure function gets a table (or a CSV/Parquet path), checks its columns here, draws on a
:class:`matplotlib.figure.Figure` made by :func:`new_figure` and hands it to :func:`save`, which writes the
PNG and the PDF atomically.

Why no ``pyplot``: a :class:`~matplotlib.figure.Figure` built directly renders with the Agg (PNG) and PDF
canvases whatever backend the calling process has selected, keeps no global figure registry (nothing leaks
between figures, threads or tests), and never tries to open a window on a headless machine.
"""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from swarmkit.atomic import atomic_path
from swarmkit.errors import SwarmkitError

#: A figure's input: a table already in memory, or the path of a CSV or Parquet file.
TableInput = pd.DataFrame | str | os.PathLike[str]
#: One table or several (one file per series, say), concatenated after each is checked.
Tables = TableInput | Sequence[TableInput]

#: Okabe & Ito (2008) colour-blind-safe palette.
OKABE_ITO: Mapping[str, str] = {
    "black": "#000000",
    "orange": "#E69F00",
    "sky": "#56B4E9",
    "green": "#009E73",
    "yellow": "#F0E442",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "purple": "#CC79A7",
}
GREY = "#7F7F7F"
#: Colour cycle for an open-ended number of series (yellow last: it is faint on white).
CYCLE: tuple[str, ...] = tuple(
    OKABE_ITO[k] for k in ("blue", "vermillion", "green", "purple", "orange", "sky", "black", "yellow")
)

#: Saved size of a standard figure [in]; with the fonts below every text is >= 10 pt on the page.
FIGSIZE = (7.0, 4.4)
DPI = 150

#: House style. Font sizes are in points at the saved size (the figure is not scaled when saved).
STYLE: Mapping[str, Any] = {
    "font.family": "DejaVu Sans",
    "font.size": 11,
    "axes.titlesize": 11,
    "figure.titlesize": 12,
    "axes.labelsize": 11,
    "xtick.labelsize": 10,
    "ytick.labelsize": 10,
    "legend.fontsize": 10,
    "legend.title_fontsize": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.prop_cycle": mpl.cycler(color=list(CYCLE)),
    "legend.framealpha": 0.9,
    "pdf.fonttype": 3,  # Type 3 subsets: 3x faster to write than TrueType (42), text still extractable
    "savefig.dpi": DPI,
}

_READERS = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}


def source_of(df: pd.DataFrame) -> str:
    """The name to blame in an error about ``df``: its file, or a generic phrase for an in-memory table."""
    return str(df.attrs.get("source", "the input table"))


def read_table(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Read a figure's input table from CSV or Parquet, chosen by the file's extension.

    The file name is kept in ``df.attrs["source"]`` so that a later column check can name the file.
    """
    p = Path(path)
    suffixes = [s.lower() for s in p.suffixes]
    if suffixes[-2:] == [".csv", ".gz"]:
        kind = "csv"
    else:
        kind = _READERS.get(p.suffix.lower(), "")
    if not kind:
        raise SwarmkitError(
            f"{p}: unknown table format {p.suffix or '(no extension)'!r}; expected .csv or .parquet"
        )
    if not p.is_file():
        raise SwarmkitError(f"{p}: no such file; expected a {kind.upper()} table")
    try:
        df = pd.read_csv(p) if kind == "csv" else pd.read_parquet(p)
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise SwarmkitError(f"{p}: cannot read it as {kind.upper()} ({exc})") from None
    df.attrs["source"] = str(p)
    return df


def as_table(data: TableInput) -> pd.DataFrame:
    """A DataFrame for ``data`` (read from disk when it is a path)."""
    if isinstance(data, pd.DataFrame):
        return data
    if isinstance(data, str | os.PathLike):
        return read_table(data)
    raise SwarmkitError(f"expected a DataFrame or a CSV/Parquet path, got {type(data).__name__}")


def _require_one(
    data: TableInput,
    numeric: Sequence[str],
    other: Sequence[str],
    *,
    what: str,
    nullable: Sequence[str],
    optional_numeric: Sequence[str],
    optional_other: Sequence[str],
    aliases: Mapping[str, str],
) -> pd.DataFrame:
    df = as_table(data)
    src = source_of(df)
    renames = {a: n for a, n in aliases.items() if n not in df.columns and a in df.columns}
    if renames:
        df = df.rename(columns=renames)
    expected = [*numeric, *other]
    missing = [c for c in expected if c not in df.columns]
    if missing:
        s = "s" if len(missing) > 1 else ""
        raise SwarmkitError(
            f"{src}: missing column{s} {', '.join(repr(c) for c in missing)} in the {what} table; "
            f"expected columns {', '.join(expected)}"
        )
    if len(df) == 0:
        raise SwarmkitError(f"{src}: the {what} table has no rows; expected at least one")
    present = [c for c in (*optional_numeric, *optional_other) if c in df.columns]
    out = df[expected + present].copy()
    for c in (*numeric, *(c for c in optional_numeric if c in present)):
        col = pd.to_numeric(out[c], errors="coerce")
        bad = col.isna() & ~out[c].isna()
        if bad.any():
            raise SwarmkitError(
                f"{src}: column {c!r} holds non-numeric value {out[c][bad].iloc[0]!r}; expected numbers"
            )
        if c not in nullable and col.isna().any():
            raise SwarmkitError(
                f"{src}: column {c!r} has {int(col.isna().sum())} missing value(s); expected none"
            )
        out[c] = col
    out["_source"] = src
    out.attrs["source"] = src
    return out


def require(
    data: TableInput | Sequence[TableInput],
    numeric: Sequence[str] = (),
    other: Sequence[str] = (),
    *,
    what: str,
    nullable: Sequence[str] = (),
    optional_numeric: Sequence[str] = (),
    optional_other: Sequence[str] = (),
    aliases: Mapping[str, str] | None = None,
) -> pd.DataFrame:
    """Check that one or several tables have the columns a figure needs; return them as one table.

    ``numeric`` columns must hold numbers with no missing values, ``other`` columns (labels, booleans) must
    be present; ``nullable`` numeric columns may have missing values (drawn as gaps); ``optional_*``
    columns are kept (and checked) when present; ``aliases`` maps another producer's column name to the
    contract's (used only when the contract's name is absent). Several tables (one file per series, say)
    are checked one by one and concatenated; the result has only the named columns plus ``_source``, the
    file each row came from. ``what`` names the figure's table in the message, which names the file and
    every missing column, so a user fixes the producing step in one go.
    """
    parts = [data] if isinstance(data, pd.DataFrame | str | os.PathLike) else list(data)
    if not parts:
        raise SwarmkitError(f"{what}: no input table given; expected at least one")
    kw = {
        "what": what,
        "nullable": nullable,
        "optional_numeric": optional_numeric,
        "optional_other": optional_other,
        "aliases": aliases or {},
    }
    checked = [_require_one(p, numeric, other, **kw) for p in parts]
    out = checked[0] if len(checked) == 1 else pd.concat(checked, ignore_index=True)
    out.attrs["source"] = ", ".join(dict.fromkeys(part.attrs["source"] for part in checked))
    return out


def check_values(df: pd.DataFrame, column: str, allowed: Sequence[str]) -> None:
    """Fail with a clear message when a label column holds a value outside ``allowed``."""
    values = df[column].astype(str)
    bad = sorted(set(values) - set(allowed))
    if bad:
        raise SwarmkitError(
            f"{source_of(df)}: column {column!r} holds {', '.join(repr(b) for b in bad)}; "
            f"expected one of {', '.join(repr(a) for a in allowed)}"
        )


def as_bool(df: pd.DataFrame, column: str) -> np.ndarray:
    """A boolean column read leniently (bool, 0/1, or the strings true/false as CSV writers spell them)."""
    col = df[column]
    if col.dtype == bool:
        return col.to_numpy()
    mapping = {"true": True, "false": False, "1": True, "0": False, "1.0": True, "0.0": False}
    text = col.astype(str).str.strip().str.lower()
    bad = ~text.isin(mapping)
    if bad.any():
        raise SwarmkitError(
            f"{source_of(df)}: column {column!r} holds {col[bad].iloc[0]!r}; expected true/false (or 1/0)"
        )
    return text.map(mapping).to_numpy(dtype=bool)


@contextlib.contextmanager
def style() -> Iterator[None]:
    """The house style for the duration of one figure (does not change the caller's rcParams)."""
    with mpl.rc_context(dict(STYLE)):
        yield


def new_figure(figsize: tuple[float, float] = FIGSIZE) -> tuple[Figure, Any]:
    """A figure with one axes and constrained layout (so no label is clipped when saved)."""
    fig = Figure(figsize=figsize, dpi=DPI, layout="constrained")
    ax = fig.add_subplot()
    return fig, ax


def title(case: str, text: str) -> str:
    """A figure title that names the case study first: "Case B1 — Correlation during learning"."""
    return f"Case {case} — {text}"


def set_title(fig: Figure, case: str, text: str) -> None:
    """Title the whole figure (not one axes): constrained layout then keeps it inside the saved image even
    when it is wider than the axes, e.g. next to a legend placed outside."""
    fig.suptitle(title(case, text))


def output_paths(out: str | os.PathLike[str]) -> tuple[Path, Path]:
    out = Path(out)
    return out.with_suffix(".png"), out.with_suffix(".pdf")


def save(fig: Figure, out: str | os.PathLike[str]) -> list[Path]:
    """Write ``out``.png (150 dpi) and ``out``.pdf atomically; return both paths.

    The PDF's creation date is left out and the PNG carries only the matplotlib version, so the same data
    give the same bytes on the same installation (figures can be compared with ``sha256sum``).
    """
    png, pdf = output_paths(out)
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", dpi=DPI, metadata={"Software": None})
    with atomic_path(pdf) as tmp:
        fig.savefig(tmp, format="pdf", metadata={"CreationDate": None, "ModDate": None})
    return [png, pdf]


def legend_outside_if_crowded(ax: Any, n_entries: int, *, threshold: int = 6, **kw: Any) -> None:
    """A legend inside the axes for a few entries, to the right of it for many (it would hide data)."""
    if n_entries > threshold:
        kw = {**kw, "loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0}
    ax.legend(**kw)


def span(lo: float, hi: float) -> tuple[float, float]:
    """Axis limits for data from ``lo`` to ``hi``; widened by one unit when they are equal (a table with a
    single sample), since matplotlib cannot draw a zero-width axis."""
    lo, hi = float(lo), float(hi)
    return (lo - 0.5, hi + 0.5) if hi <= lo else (lo, hi)


def fmt_count(n: int, unit: str) -> str:
    """``"1 run"`` / ``"100 runs"``, ``"2 entries"``."""
    if n == 1:
        return f"{n} {unit}"
    plural = unit[:-1] + "ies" if unit.endswith("y") and unit[-2:-1] not in "aeiou" else unit + "s"
    return f"{n} {plural}"


_NUM = re.compile(r"(\d+)")


def natural_key(text: str) -> list[Any]:
    """Sort key that puts "VS2" before "VS10"."""
    return [int(t) if t.isdigit() else t.lower() for t in _NUM.split(text)]


def mean_std_by_time(df: pd.DataFrame, value: str = "fitness") -> pd.DataFrame:
    """Per sample time: mean, standard deviation (ddof 0, as numpy's and the original's) and run count.

    Runs are expected on one time grid (the engine logs every 0.5 s); where a run is shorter, the later
    times simply average over fewer runs. Times are compared after rounding to 1 µs, so float32 times read
    back from Parquet and float64 times from CSV land on the same sample.
    """
    t = df["time"].to_numpy(dtype=float).round(6)
    g = pd.DataFrame({"time": t, "v": df[value].to_numpy(dtype=float)}).groupby("time", sort=True)["v"]
    out = pd.DataFrame({"mean": g.mean(), "std": g.std(ddof=0), "count": g.count()}).reset_index()
    return out
