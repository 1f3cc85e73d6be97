"""A results store with one Parquet file per sweep point, safe against a killed process.

Layout of a store directory::

    <directory>/manifest.json        what produced the points (written by the caller)
    <directory>/points/<key>.parquet  one finished point each

Every file is written to a temporary name in the same folder, flushed to disk, and then
renamed over its final name with :func:`os.replace`, so a final name always holds a complete
file. Temporary files left behind by a killed process end in ``.tmp`` and are never listed.
Nothing here knows what a point means: keys are opaque names chosen by the caller.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO, Any

import pandas as pd

from gocfdr_des.errors import ScenarioError
from gocfdr_des.results.files import MANIFEST_JSON, POINTS_DIR

POINT_SUFFIX = ".parquet"
TEMP_SUFFIX = ".tmp"
MAX_KEY_LENGTH = 200
_KEY_RE = re.compile(r"[A-Za-z0-9_.-]+")


def validate_key(key: str) -> str:
    """Return ``key`` if it can name a point file, else raise :class:`ScenarioError`.

    A key is 1 to ``MAX_KEY_LENGTH`` characters from ``A-Z a-z 0-9 _ . -``, so it is a
    plain file name on every platform and can never reach outside the points folder.
    """
    if not isinstance(key, str) or _KEY_RE.fullmatch(key) is None:
        raise ScenarioError(
            f"point key {key!r} is not allowed: use only letters, digits, '_', '.' and '-'",
            path="key",
        )
    if len(key) > MAX_KEY_LENGTH:
        raise ScenarioError(
            f"point key {key[:40]!r}... has {len(key)} characters; at most {MAX_KEY_LENGTH}",
            path="key",
        )
    return key


def _fsync_dir(directory: Path) -> None:
    """Flush a folder entry (the rename) to disk where the platform allows it."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:  # e.g. Windows cannot open a folder
        return
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)


def atomic_write(path: Path, write: Callable[[IO[bytes]], None]) -> Path:
    """Write ``path`` through ``write(handle)`` so that it appears complete or not at all.

    The bytes go to a temporary file in the same folder (same file system, so the rename is
    atomic), which is fsynced and then moved over ``path`` with :func:`os.replace`. On any
    error the temporary file is removed and the error propagates.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=TEMP_SUFFIX)
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)
    return path


class PointStore:
    """One Parquet file per finished sweep point, plus a JSON manifest, under ``directory``."""

    def __init__(self, directory: str | Path):
        self.directory = Path(directory)
        self.points_dir = self.directory / POINTS_DIR
        self.manifest_path = self.directory / MANIFEST_JSON

    def __repr__(self) -> str:
        return f"PointStore({str(self.directory)!r})"

    def path(self, key: str) -> Path:
        """The final file name of point ``key`` (validated)."""
        return self.points_dir / f"{validate_key(key)}{POINT_SUFFIX}"

    def write(self, key: str, frame: pd.DataFrame) -> Path:
        """Store ``frame`` as point ``key`` atomically, replacing any earlier version."""
        path = self.path(key)
        return atomic_write(path, lambda handle: frame.to_parquet(handle))

    def has(self, key: str) -> bool:
        """Whether point ``key`` is finished (its final file exists)."""
        return self.path(key).is_file()

    def read(self, key: str) -> pd.DataFrame:
        """Read point ``key``; :class:`KeyError` if it is not in the store."""
        path = self.path(key)
        if not path.is_file():
            raise KeyError(f"point {key!r} is not in {self.points_dir}")
        return pd.read_parquet(path)

    def keys(self) -> list[str]:
        """Keys of all finished points, sorted; temporary files are ignored."""
        if not self.points_dir.is_dir():
            return []
        found = []
        for entry in self.points_dir.iterdir():
            name = entry.name
            if name.endswith(POINT_SUFFIX) and entry.is_file():
                key = name[: -len(POINT_SUFFIX)]
                if _KEY_RE.fullmatch(key):
                    found.append(key)
        return sorted(found)

    def read_all(self, keys: Iterable[str] | None = None) -> pd.DataFrame:
        """Concatenate points in the order of ``keys`` (default: :meth:`keys`).

        The result has a fresh ``RangeIndex``; an empty selection gives an empty frame.
        """
        selected = self.keys() if keys is None else list(keys)
        frames = [self.read(key) for key in selected]
        if not frames:
            return pd.DataFrame()
        return pd.concat(frames, ignore_index=True)

    def write_manifest(self, data: dict[str, Any]) -> Path:
        """Write ``manifest.json`` atomically (``data`` must be JSON-serialisable)."""
        text = json.dumps(data, indent=2) + "\n"
        return atomic_write(self.manifest_path, lambda handle: handle.write(text.encode("utf-8")))

    def read_manifest(self) -> dict[str, Any] | None:
        """The manifest, or ``None`` if the store has none yet."""
        try:
            text = self.manifest_path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return None
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ScenarioError(
                f"is not valid JSON ({exc.msg} at line {exc.lineno})",
                source=str(self.manifest_path),
            ) from exc
        if not isinstance(data, dict):
            raise ScenarioError(
                f"must hold a JSON object, not {type(data).__name__}",
                source=str(self.manifest_path),
            )
        return data

    def check_compatible(self, config_hash: str) -> None:
        """Refuse a store whose manifest records another ``config_hash``.

        A store without a manifest is accepted (nothing recorded to compare against), so a
        resumed sweep can never mix points of two configurations as long as the caller
        writes the manifest before the first point.
        """
        manifest = self.read_manifest()
        if manifest is None:
            return
        stored = manifest.get("config_hash")
        if stored != config_hash:
            raise ScenarioError(
                f"the directory holds results of another configuration (config_hash "
                f"{stored!r}, this run has {config_hash!r}); resuming would mix the two: "
                f"use a fresh output directory or the original configuration",
                path="config_hash",
                source=str(self.directory),
            )


def prepare_point_store(out_dir, manifest: dict, resume: bool) -> PointStore | None:
    """The run directory's point store: checked against ``manifest`` when resuming,
    emptied otherwise; ``None`` without an output directory."""
    if out_dir is None:
        return None
    point_store = PointStore(out_dir)
    if resume:
        point_store.check_compatible(manifest["config_hash"])
    else:
        for stale in point_store.keys():  # noqa: SIM118 (a store, not a dict)
            point_store.path(stale).unlink()
    point_store.write_manifest(manifest)
    return point_store
