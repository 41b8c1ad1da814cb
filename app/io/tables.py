"""CSV in and out: trajectories read back from any CSV the tool writes, and large result tables
written fast (polars' CSV reader and writer, not per-row Python).

Trajectory columns: ``dtheta0..dtheta5`` in degrees (``dtheta0_deg`` .. also accepted) and an
optional time column ``t``, ``t_s`` or ``time`` in seconds. Columns of results, whose names end
in a unit (``holding_R2_nmm``, ``x_mm``, ...), are ignored, so the tool's own outputs load as
trajectories. Comma, semicolon or tab separated (read off the header line). Numbers are written
without ``-0``: values are rounded to the column's decimals first, then ``+ 0.0`` turns -0.0
into 0.0.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from app.core.errors import TrajectoryError, choice_error

JOINT_COLUMNS = tuple(f"dtheta{i}" for i in range(6))
TIME_COLUMNS = ("t", "t_s", "time")
TIME_UNITS = ("s", "ms")
# Times that look like milliseconds: a median step of 1 or more and a span of a minute or more
# when read as seconds (a 1 kHz recording of 2 s in ms: steps of 1, span 2000); a few keyframes
# 1 s apart are not taken for milliseconds.
MS_LIKE_STEP = 1.0
MS_LIKE_SPAN = 60.0
SEPARATORS = {",": "comma", ";": "semicolon", "\t": "tab"}
# Larger files are refused before parsing. A 1,000,000-row trajectory of seven columns is about
# 60 MiB; the tool's own torque table of the same rows about 210 MiB.
MAX_TRAJECTORY_BYTES = 512 * 2**20  # files given on the command line or to the Python API
MAX_UPLOAD_BYTES = 64 * 2**20  # a browser upload (it travels over the websocket)
_RESULT_COLUMN = re.compile(r".+_(nmm|mm|nm|n|kg|w|rpm|deg_s|rad_s|pct|frac)$", re.IGNORECASE)
CHUNK_ROWS = 200_000  # rows per written block (bounded memory, a progress step)


@dataclass(frozen=True)
class TrajectoryTable:
    """A parsed trajectory: t_s (N,) s or None; dtheta_deg (N, 6); ignored result columns."""

    t_s: np.ndarray | None
    dtheta_deg: np.ndarray
    ignored: tuple[str, ...]


def _canonical(name: str) -> str | None:
    """'dtheta3' for 'dtheta3' or 'dtheta3_deg', 't' for a time column, else None."""
    low = name.strip().lower()
    if low in TIME_COLUMNS:
        return "t"
    m = re.fullmatch(r"dtheta([0-5])(_deg)?", low)
    return f"dtheta{m.group(1)}" if m else None


def _separator(header_line: str) -> str:
    counts = {sep: header_line.count(sep) for sep in SEPARATORS}
    sep = max(counts, key=counts.__getitem__)
    if counts[sep] == 0:
        raise TrajectoryError(
            f"header {header_line.strip()[:80]!r} has one column: expected the columns "
            f"{list(JOINT_COLUMNS)} (degrees) and optionally one of {list(TIME_COLUMNS)} "
            "(seconds), separated by commas, semicolons or tabs"
        )
    return sep


def decode(data: bytes, what: str) -> str:
    """UTF-8 text of ``data`` (a byte-order mark dropped), or a TrajectoryError."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise TrajectoryError(f"{what} is not UTF-8 text: expected a CSV file") from None


def read_trajectory_table(
    data: bytes | str,
    limits_deg: tuple[Sequence[float], Sequence[float]],
    max_bytes: int = MAX_TRAJECTORY_BYTES,
    what: str = "the trajectory file",
    time_unit: str | None = None,
) -> TrajectoryTable:
    """Parse and check a trajectory CSV (see the module docstring).

    ``limits_deg`` = (lowest, highest) permitted increment per joint. Every value must be
    finite and within them; t must increase strictly. Errors name the row (the header is row
    1), the column, the value and the valid range. ``time_unit``: 's' or 'ms' for the time
    column; None reads seconds and warns when the steps look like milliseconds.
    """
    import polars as pl  # imported here: start-up of the app and CLI stays quick

    if time_unit not in (None, *TIME_UNITS):
        raise choice_error("time_unit", time_unit, TIME_UNITS)

    raw = data.encode("utf-8") if isinstance(data, str) else data
    raw = raw.removeprefix(b"\xef\xbb\xbf")  # spreadsheets often write a byte-order mark
    if len(raw) > max_bytes:
        raise TrajectoryError(
            f"{what} has {len(raw) / 2**20:.1f} MiB: expected at most {max_bytes / 2**20:.0f} MiB "
            "(a 1,000,000-row trajectory of seven columns is about 60 MiB)"
        )
    header_line = decode(raw.split(b"\n", 1)[0], what)
    if not header_line.strip():
        raise TrajectoryError(f"{what} is empty: expected a header row")
    sep = _separator(header_line)
    raw_names = header_line.rstrip("\r").split(sep)
    header = [h.strip() for h in raw_names]
    roles = [_canonical(h) for h in header]
    missing = [c for c in JOINT_COLUMNS if c not in roles]
    if missing:
        raise TrajectoryError(
            f"header {header} lacks {missing}: expected columns {list(JOINT_COLUMNS)} (degrees, "
            f"or dtheta0_deg ...) and optionally t (seconds: t, t_s or time)"
        )
    unknown = [h for h, r in zip(header, roles, strict=True) if r is None]
    not_results = [h for h in unknown if not _RESULT_COLUMN.fullmatch(h)]
    if not_results:
        raise TrajectoryError(
            f"unknown columns {not_results}: expected {list(JOINT_COLUMNS)} and t "
            "(result columns ending in a unit, such as holding_R2_nmm, are ignored)"
        )
    repeated = sorted({r for r in roles if r is not None and roles.count(r) > 1})
    if repeated:
        names = sorted({h for h, r in zip(header, roles, strict=True) if r in repeated})
        raise TrajectoryError(
            f"columns {names} appear more than once (as {repeated}): expected each once"
        )
    index = sorted(i for i, r in enumerate(roles) if r is not None)
    names = [r for r in roles if r is not None]  # polars keeps the file's column order
    lo, hi = (np.asarray(v, dtype=float) for v in limits_deg)
    values = _read_numbers(pl, raw, sep, [raw_names[i] for i in index])
    if values is not None and not np.isnan(values).any():
        # the fast path: every cell a number, no blank line; only the ranges are left to check
        rows = np.arange(len(values)) + 2
        cells = None
    else:
        values, cells, rows = _read_cells(pl, raw, sep, index, names, what)
    if values.shape[0] == 0:
        raise TrajectoryError(f"{what} has a header but no samples: expected >= 1 row")
    dtheta = values[:, [names.index(c) for c in JOINT_COLUMNS]]
    _check_numbers(dtheta, cells, rows, lo, hi, raw, sep, len(header))
    t = None
    if "t" in names:
        t = values[:, names.index("t")]
        _check_time(t, cells, rows)
        t = _in_seconds(t, time_unit, what)
    return TrajectoryTable(t, dtheta, tuple(unknown))


def _in_seconds(t: np.ndarray, time_unit: str | None, what: str) -> np.ndarray:
    """t in seconds. Unstated, times that look like milliseconds (MS_LIKE_*) are read as
    seconds, with a warning naming the fix."""
    if time_unit == "ms":
        return t * 1e-3
    if time_unit is None and t.shape[0] > 1:
        step, span = float(np.median(np.diff(t))), float(t[-1] - t[0])
        if step >= MS_LIKE_STEP and span >= MS_LIKE_SPAN:
            warnings.warn(
                f"{what}: the time column's median step is {step:g} over {span:g}, which looks "
                "like milliseconds; read as seconds (say --time-unit ms or s to settle it)",
                UserWarning,
                stacklevel=3,
            )
    return t


def _read_numbers(pl, raw: bytes, sep: str, columns: list[str]) -> np.ndarray | None:
    """The selected columns parsed straight to float64 (N, k), or None if any cell is not a
    number (then :func:`_read_cells` finds which, with its row)."""
    try:
        frame = pl.read_csv(
            raw,
            separator=sep,
            columns=columns,
            schema_overrides={c: pl.Float64 for c in columns},
        )
    except pl.exceptions.PolarsError:
        return None
    if frame.columns != columns:
        return None
    return frame.to_numpy()


def _read_cells(pl, raw: bytes, sep: str, index: list[int], names: list[str], what: str):
    """The slow, diagnostic path: cells as text, blank lines dropped; (values, cells, rows)."""
    try:
        frame = pl.read_csv(raw, separator=sep, infer_schema=False, columns=index)
    except pl.exceptions.PolarsError as exc:
        first = str(exc).strip().splitlines()[0]
        if "utf-8" in first.lower() or "utf8" in first.lower():
            raise TrajectoryError(f"{what} is not UTF-8 text: expected a CSV file") from None
        raise TrajectoryError(f"{what} is not a readable CSV: {first}") from None
    strings = frame.select(
        [pl.col(c).str.strip_chars().alias(r) for c, r in zip(frame.columns, names, strict=True)]
    )
    blank = strings.select(pl.all_horizontal(pl.all().is_null() | (pl.all() == ""))).to_series()
    keep = ~blank.to_numpy()
    if not keep.any():
        raise TrajectoryError(f"{what} has a header but no samples: expected >= 1 row")
    values = strings.select(pl.all().cast(pl.Float64, strict=False)).to_numpy()[keep]
    return values, strings.filter(pl.Series(keep)), np.flatnonzero(keep) + 2


def _check_numbers(dtheta, cells, rows, lo, hi, raw: bytes, sep: str, n_header: int) -> None:
    nan = np.isnan(dtheta)
    if nan.any():
        i, j = np.argwhere(nan)[0]
        cell = cells[f"dtheta{j}"][int(i)]  # NaN: the diagnostic path was taken
        if cell is None or cell == "":
            count = _field_count(raw, int(rows[i]), sep)
            if count != n_header:
                raise TrajectoryError(
                    f"row {rows[i]} has {count} values: expected {n_header} like the header"
                )
        if cell is None or cell == "" or cell.lower() not in ("nan", "+nan", "-nan"):
            raise TrajectoryError(
                f"row {rows[i]}, dtheta{j} = {cell!r} is not a number: expected an increment "
                f"in degrees within the permitted range [{lo[j]:g}, {hi[j]:g}] deg of R{j}"
            )
    bad = ~np.isfinite(dtheta) | (dtheta < lo) | (dtheta > hi)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise TrajectoryError(
            f"row {rows[i]}, dtheta{j} = {_cell(cells, f'dtheta{j}', i, dtheta[i, j])} is invalid: "
            "expected a "
            f"finite increment within the permitted range [{lo[j]:g}, {hi[j]:g}] deg of R{j}"
        )


def _check_time(t: np.ndarray, cells, rows) -> None:
    nan = np.isnan(t)
    if nan.any():
        i = int(np.flatnonzero(nan)[0])
        cell = cells["t"][i]
        if cell is None or cell.lower() not in ("nan", "+nan", "-nan"):
            raise TrajectoryError(
                f"row {rows[i]}, t = {cell!r} is not a number: expected a time in seconds"
            )
    finite = np.isfinite(t)
    step_ok = np.concatenate([[True], np.diff(t) > 0])
    bad = ~(finite & step_ok)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        after = f" greater than the previous row's {t[i - 1]:g} s" if i > 0 else " (s)"
        raise TrajectoryError(
            f"row {rows[i]}, t = {_cell(cells, 't', i, t[i])} is invalid: "
            f"expected a finite time{after}"
        )


def _cell(cells, name: str, i: int, value: float) -> str:
    """The cell as written in the file where the text was kept, else the number read."""
    return cells[name][int(i)] if cells is not None else f"{value:g}"


def _field_count(raw: bytes, row: int, sep: str) -> int:
    """Number of fields on spreadsheet row ``row`` (1 = header); only called on an error."""
    line = raw.split(b"\n", row)[row - 1]
    return len(line.rstrip(b"\r").split(sep.encode()))


# ---- writing ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Column:
    """One written column: its header name, values (N,) and decimals."""

    name: str
    values: np.ndarray
    decimals: int


def write_csv(
    out: Path | BinaryIO,
    columns: Sequence[Column],
    progress: Callable[[int], None] | None = None,
    header: bool = True,
) -> None:
    """Write ``columns`` as a comma-separated table in blocks of CHUNK_ROWS rows (to an open
    file: appended, with the header line only if ``header``).

    Each value is rounded to its column's decimals (no ``-0``); ``progress(rows)`` is called
    after each block.
    """
    import polars as pl

    n = len(columns[0].values) if columns else 0
    names = [c.name for c in columns]

    def block(i: int, j: int) -> pl.DataFrame:
        return pl.DataFrame(
            {c.name: np.round(c.values[i:j], c.decimals) + 0.0 for c in columns},
            schema={name: pl.Float64 for name in names},
        )

    def write(fh: BinaryIO) -> None:
        if n == 0 and header:
            fh.write((",".join(names) + "\n").encode())
        for i in range(0, n, CHUNK_ROWS):
            j = min(i + CHUNK_ROWS, n)
            block(i, j).write_csv(fh, include_header=header and i == 0)
            if progress is not None:
                progress(j - i)

    if isinstance(out, Path):
        with out.open("wb") as fh:
            write(fh)
    else:
        write(out)


def csv_text(columns: Sequence[Column]) -> str:
    """The table of :func:`write_csv` as text (for a browser download)."""
    import io

    buf = io.BytesIO()
    write_csv(buf, columns)
    return buf.getvalue().decode("utf-8")
