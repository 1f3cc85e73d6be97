"""The output folder of a run: checked, locked, and never a place where the user loses files.

Rules (each refusal is a :class:`ScenarioError`, exit status 2):

- ``--out`` must name a folder: not ``""``, not a file or a device such as ``/dev/null``,
  not a path under a file, and one this user can write into.
- One run at a time: the folder is locked with ``fcntl.flock`` on ``.gocfdr.lock`` for the
  whole run, so a second run into the same folder is refused at once (the lock goes with
  the process, so a killed run never leaves a stale lock).
- A folder that is not empty must hold a run of this very configuration (its
  ``manifest.json`` has the same config hash) unless ``force``; ``resume`` needs a manifest.
- The manifest lists every file the tool wrote (``files``, relative paths). The tool deletes
  only stale point files it wrote (listed there, or carrying a point identity); everything
  else in the folder is kept, with ``force`` too.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Any

from gocfdr_des.errors import ScenarioError
from gocfdr_des.results.files import MANIFEST_JSON, POINTS_DIR
from gocfdr_des.results.point_store import POINT_SUFFIX, TEMP_SUFFIX, PointStore

LOCK_FILE = ".gocfdr.lock"

try:  # POSIX
    import fcntl
except ImportError:  # pragma: no cover - Windows: no lock
    fcntl = None  # type: ignore[assignment]


def _snapshot(root: Path) -> dict[str, tuple[int, int]]:
    found: dict[str, tuple[int, int]] = {}
    for dirpath, _dirs, names in os.walk(root):
        for name in names:
            path = Path(dirpath) / name
            with contextlib.suppress(OSError):
                stat = path.lstat()
                found[path.relative_to(root).as_posix()] = (stat.st_size, stat.st_mtime_ns)
    found.pop(LOCK_FILE, None)
    return found


def _check_path(out_dir: str | Path, resume: bool) -> Path:
    if str(out_dir).strip() == "":
        raise ScenarioError("must name a folder, not an empty string", path="--out")
    out = Path(out_dir)
    if resume and not out.is_dir():
        raise ScenarioError(
            f"--resume continues an earlier run, and {str(out)!r} does not exist", path="--out"
        )
    if out.exists() and not out.is_dir():
        what = "a file" if out.is_file() else "not a regular folder (a device or socket)"
        raise ScenarioError(f"{str(out)!r} is {what}; give a folder", path="--out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        if isinstance(exc, NotADirectoryError | FileExistsError):
            reason = "a part of the path is a file, not a folder"
        raise ScenarioError(f"cannot create folder {str(out)!r}: {reason}", path="--out") from None
    return out


class OutputFolder:
    """Open with :meth:`open` (checks, lock, stale points), close with :meth:`close`."""

    def __init__(self, out_dir: str | Path, manifest: dict[str, Any], *, resume: bool, force: bool):
        self.out = _check_path(out_dir, resume)
        self.manifest = manifest
        self.resume = resume
        self.force = force
        self._lock_fd: int | None = None
        self._before: dict[str, tuple[int, int]] = {}
        self._owned: set[str] = set()

    def _lock(self) -> None:
        try:
            fd = os.open(self.out / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise ScenarioError(
                f"cannot write into {str(self.out)!r}: {exc.strerror}", path="--out"
            ) from None
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                raise ScenarioError(
                    f"another gocfdr run is writing into {str(self.out)!r} (it holds "
                    f"{LOCK_FILE}); wait for it to finish or choose another folder",
                    path="--out",
                ) from None
        self._lock_fd = fd

    def open(self) -> PointStore:
        """Check and lock the folder; the point store of this run (manifest written)."""
        self._lock()
        try:
            return self._open()
        except BaseException:
            self.release()
            raise

    def _open(self) -> PointStore:
        store = PointStore(self.out, self.manifest["config_hash"])
        try:
            old = store.read_manifest()
        except ScenarioError:
            if not self.force:
                raise
            old = None
        contents = [e.name for e in self.out.iterdir() if e.name != LOCK_FILE]
        this_hash = self.manifest["config_hash"]
        if self.resume:
            if old is None:
                raise ScenarioError(
                    f"--resume needs the manifest.json of an earlier run in {str(self.out)!r}, "
                    "and there is none: nothing to continue (run without --resume)",
                    path="--out",
                )
            store.check_compatible(this_hash)
        elif contents and not self.force:
            if old is None:
                raise ScenarioError(
                    f"{str(self.out)!r} is not empty and holds no gocfdr run (no {MANIFEST_JSON}); "
                    "choose a new or empty folder, or pass --force to write into it "
                    "(files the tool did not write are kept)",
                    path="--out",
                )
            if old.get("config_hash") != this_hash:
                raise ScenarioError(
                    f"{str(self.out)!r} holds a run of another configuration (config_hash "
                    f"{old.get('config_hash')!r}, this run {this_hash!r}); choose another "
                    "folder, or pass --force to replace that run's files",
                    path="--out",
                )
        listed = old.get("files") if isinstance(old, dict) else None
        self._owned = (
            {str(f) for f in listed if isinstance(f, str)} if isinstance(listed, list) else set()
        )
        if not self.resume:
            self._remove_stale_points(store)
        self._before = _snapshot(self.out)
        self._owned &= set(self._before)
        self.manifest["files"] = sorted(self._owned | {MANIFEST_JSON})
        store.write_manifest(self.manifest)
        return store

    def _remove_stale_points(self, store: PointStore) -> None:
        """Delete point files of an earlier run, and only those the tool wrote."""
        if not store.points_dir.is_dir():
            return
        for entry in store.points_dir.iterdir():
            rel = f"{POINTS_DIR}/{entry.name}"
            if not entry.is_file() or not entry.name.endswith((POINT_SUFFIX, TEMP_SUFFIX)):
                continue
            ours = rel in self._owned or (
                entry.name.endswith(POINT_SUFFIX) and store.identity(entry) is not None
            )
            if ours:
                entry.unlink()
                self._owned.discard(rel)

    def close(self, manifest: dict[str, Any]) -> None:
        """Record the files this run wrote in ``manifest`` (written by the caller next)."""
        now = _snapshot(self.out)
        written = {rel for rel, stat in now.items() if self._before.get(rel) != stat}
        manifest["files"] = sorted(((self._owned & set(now)) | written) | {MANIFEST_JSON})

    def release(self) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)  # closing the descriptor drops the flock
            self._lock_fd = None
