"""Reading and writing one run directory: tidy CSV tables plus JSON side files.

Reporting reads only these files (their names are in :mod:`gocfdr_des.results.files`);
nothing here imports the simulator.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import pandas as pd

from gocfdr_des.results.point_store import file_mode


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value


def _atomic_write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, file_mode())  # mkstemp makes 0600; follow the user's umask
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: Path, data: Any, *, indent: int = 2, null_non_finite: bool = True) -> None:
    """The one JSON writer: ``data`` as indented JSON (keys in insertion order), written
    atomically; non-finite numbers become ``null`` unless ``null_non_finite`` is false
    (then JSON's ``NaN`` / ``Infinity``, as the perception files have them)."""
    payload = _json_safe(data) if null_non_finite else data
    _atomic_write_text(path, json.dumps(payload, indent=indent, sort_keys=False) + "\n")


def read_json(path: Path) -> Any:
    return json.loads(path.read_text(encoding="utf-8"))


def read_jsonl(path: Path) -> list[Any]:
    """The values of a JSON Lines file, one per non-blank line."""
    lines = path.read_text(encoding="utf-8").splitlines()
    return [json.loads(line) for line in lines if line.strip()]


def write_table(path: Path, frame: pd.DataFrame) -> None:
    _atomic_write_text(path, frame.to_csv(index=False, float_format="%.10g"))


def read_table(path: Path) -> pd.DataFrame:
    return pd.read_csv(path)


class RunStore:
    """Paths and readers of one run directory."""

    def __init__(self, out_dir: str | Path):
        self.dir = Path(out_dir)

    def path(self, name: str) -> Path:
        return self.dir / name

    def exists(self, name: str) -> bool:
        return self.path(name).is_file()

    def table(self, name: str) -> pd.DataFrame:
        return read_table(self.path(name))

    def json(self, name: str) -> Any:
        return read_json(self.path(name))

    def write_table(self, name: str, frame: pd.DataFrame) -> None:
        write_table(self.path(name), frame)

    def write_json(self, name: str, data: Any) -> None:
        write_json(self.path(name), data)

    def write_text(self, name: str, text: str) -> None:
        _atomic_write_text(self.path(name), text)
