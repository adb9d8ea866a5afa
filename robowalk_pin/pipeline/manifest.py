"""Batch manifests: ``robowalk batch manifest.csv``, one trial per row, each with its own options.

A manifest is a CSV with a header row naming its columns (any order, any case; ``#`` lines are comments,
blank lines skipped):

=========  ==========================================================================================
motion     the gait file (.mot/.sto/.csv) — required
grf        its force plates (.mot or .c3d), with ``loads``
loads      the OpenSim ExternalLoads .xml of the plates
model      the human model: ``paper``, a parameter .toml, a .urdf or an OpenSim .osim
device     the RoboWalk parameters: ``paper`` or a .toml
support    the seat's share p of body weight, in [0, 1)
events     a gait-event file (CSV or C3D; :mod:`robowalk_pin.io.gait_events`)
name       the trial's report folder ``DIR/trials/<name>`` (default: the motion file's stem, made unique)
=========  ==========================================================================================

Relative paths are relative to the manifest's folder. An empty cell takes the command line's option (its
``{trial}`` is replaced by the motion file's stem, as without a manifest) or the default. Every row is checked
before anything runs or is written: a missing column, an unknown one, a file that does not exist, a bad support
value, a model or device that does not load or two rows with the same name is one error naming the row.

A CSV counts as a manifest (:func:`is_manifest`) when its header row has a ``motion`` column, or has no
``time`` column and names only manifest columns (a gait CSV always has ``time``).
"""

from __future__ import annotations

import csv
import io
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import DataFileError, RobowalkError, one_line
from ..io.bounded import MODEL_LIMIT_BYTES, read_bounded

__all__ = ["MANIFEST_COLUMNS", "ManifestTrial", "check_rows", "is_manifest", "manifest_names", "read_manifest"]

#: The columns of a manifest (``motion`` required).
MANIFEST_COLUMNS = ("motion", "grf", "loads", "model", "device", "support", "events", "name")
#: Columns naming a file (relative to the manifest's folder); ``model``/``device`` may also be ``paper``.
_FILES = ("motion", "grf", "loads", "model", "device", "events")
_NAME = re.compile(r"^[A-Za-z0-9_-][A-Za-z0-9._-]*$")


@dataclass(frozen=True)
class ManifestTrial:
    """One row of a manifest.

    Attributes:
        row: the row's number (1 = the first row after the header).
        line: its line in the file.
        motion: the gait file (absolute).
        options: its options from the row (absolute paths; only the columns it fills).
        name: its report folder name, or None for the default.
    """

    row: int
    line: int
    motion: Path
    options: dict[str, Any]
    name: str | None = None


def _rows(path: Path) -> list[tuple[int, list[str]]]:
    source = str(path)
    data = read_bounded(path, MODEL_LIMIT_BYTES, "batch manifest", lambda m: DataFileError(source, m))
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise DataFileError(source, "not a UTF-8 text file") from None
    return [(n, [c.strip() for c in r]) for n, r in enumerate(csv.reader(io.StringIO(text)), start=1)
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]


def is_manifest(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a batch manifest rather than a gait CSV (module docstring)."""
    p = Path(path)
    if p.suffix.lower() != ".csv" or not p.is_file():
        return False
    try:  # the header row only (a gait CSV may be large)
        with open(p, "rb") as fh:
            head = fh.read(1 << 16).decode("utf-8-sig", "replace")
    except OSError:
        return False
    lines = [ln for ln in head.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        return False
    header = {c.strip().lower() for c in next(csv.reader([lines[0]])) if c.strip()}
    return "motion" in header or ("time" not in header and bool(header) and header <= set(MANIFEST_COLUMNS))


def read_manifest(path: str | os.PathLike[str]) -> list[ManifestTrial]:
    """The rows of a batch manifest, checked (module docstring).

    Raises:
        DataFileError: the file cannot be read, has a missing or unknown column, no rows, an empty motion cell,
            a file that does not exist, a bad support value or a duplicate name (naming the row).
    """
    path = Path(path)
    source, folder = str(path), path.absolute().parent
    rows = _rows(path)
    if not rows:
        raise DataFileError(source, "empty manifest (expected a header row naming motion and the options)")
    line, header = rows[0]
    names = [c.lower() for c in header]
    unknown = [c for c, n in zip(header, names, strict=True) if n not in MANIFEST_COLUMNS]
    if unknown:
        raise DataFileError(source, f"unknown column(s) {', '.join(repr(c) for c in unknown)} (a manifest has "
                            f"{', '.join(MANIFEST_COLUMNS)})", line=line)
    if "motion" not in names:
        raise DataFileError(source, f"no 'motion' column (it names each trial's gait file; the header has "
                            f"{', '.join(repr(c) for c in header)})", line=line)
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise DataFileError(source, f"column(s) {', '.join(repeated)} named twice", line=line)
    if len(rows) == 1:
        raise DataFileError(source, "the manifest lists no trial (only its header row)", line=line)
    out, seen = [], {}
    for row, (line, cells) in enumerate(rows[1:], start=1):
        def bad(message: str, line: int = line, row: int = row) -> DataFileError:
            return DataFileError(source, f"row {row}: {message}", line=line)

        if len(cells) > len(names) and any(cells[len(names):]):
            raise bad(f"{len(cells)} cells for {len(names)} columns")
        value = {n: (cells[i] if i < len(cells) else "") for i, n in enumerate(names)}
        if not value["motion"]:
            raise bad("no motion file")
        options: dict[str, Any] = {}
        for key in _FILES:
            text = value.get(key, "")
            if not text:
                continue
            if key in ("model", "device") and text.lower() == "paper":
                options[key] = "paper"
                continue
            file = Path(text) if Path(text).is_absolute() else folder / text
            if not file.is_file():
                raise bad(f"{key} file {text!r} not found ({file})")
            options[key] = str(file)
        if value.get("support"):
            try:
                support = float(value["support"])
            except ValueError:
                support = float("nan")
            if not 0.0 <= support < 1.0:
                raise bad(f"support {value['support']!r} must be a number in [0, 1) (the seat's share of body weight)")
            options["support"] = support
        name = value.get("name") or None
        if name is not None and not _NAME.match(name):
            raise bad(f"name {name!r} must be one folder name of letters, digits, '.', '_' and '-' (not starting "
                      "with '.')")
        if name is not None:
            if name.casefold() in seen:
                raise bad(f"name {name!r} is also the name of row {seen[name.casefold()]}")
            seen[name.casefold()] = row
        out.append(ManifestTrial(row=row, line=line, motion=Path(options.pop("motion")), options=options, name=name))
    return out


def manifest_names(trials: list[ManifestTrial], source: str) -> list[str]:
    """The report folder names: the ``name`` column, else the motion file's stem made unique.

    Raises:
        DataFileError: a default name equals another row's name.
    """
    from .batch_trial import trial_names

    default = trial_names([t.motion for t in trials])
    names = [t.name or d for t, d in zip(trials, default, strict=True)]
    first: dict[str, ManifestTrial] = {}
    for t, n in zip(trials, names, strict=True):
        key = n.casefold()
        if key in first:
            raise DataFileError(source, f"row {t.row}: its report folder {n!r} is also that of row {first[key].row} "
                                "(give the rows distinct names)", line=t.line)
        first[key] = t
    return names


def check_rows(trials: list[ManifestTrial], options: dict[str, Any], source: str) -> list[dict[str, Any]]:
    """Each row's resolved options (the command line's ``options`` under the row's own), checked.

    The values through :class:`~robowalk_pin.pipeline.trial.TrialOptions`; each distinct model and device pair
    is loaded once.

    Raises:
        DataFileError: naming the first row whose options are bad or whose model or device does not load.
    """
    from .batch_trial import _check_options, resolve_options, trial_options
    from .trial import TrialOptions

    out, loaded = [], set()
    for t in trials:
        try:
            resolved = resolve_options({**options, **t.options})
            opts = trial_options(resolved, t.motion)
            if (opts["model"], opts["device"]) in loaded:
                TrialOptions(**opts)
            else:
                _check_options(opts)  # the values, and the model and device load
                loaded.add((opts["model"], opts["device"]))
        except RobowalkError as exc:
            raise DataFileError(source, f"row {t.row}: {one_line(exc)}", line=t.line) from None
        out.append(resolved)
    return out
