"""The numerical environment a run was made in: package versions, CPU, the SIMD level
numpy dispatches to, BLAS, and the environment variables that change either.

A manifest records it (``manifest["environment"]``) so that a rerun that differs can say
why. Two runs of the same lock on the same machine share a :func:`fingerprint`; only then
are their results promised to be byte-identical (see ``docs/reproducibility.md``).
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

#: the simulator's own dependencies whose versions can change a result of ``gocfdr run``
#: (numerics, files, physics, figures): these decide whether two runs are bit for bit equal
SIMULATOR_PACKAGES = (
    "numpy",
    "scipy",
    "pandas",
    "pyarrow",
    "simpy",
    "mujoco",
    "matplotlib",
    "pillow",
    "pydantic",
    "pint",
    "salib",
)

#: every distribution recorded: the simulator's, and the ML extras' (perception, the SLM)
RESULT_PACKAGES = (
    *SIMULATOR_PACKAGES,
    "torch",
    "transformers",
    "peft",
    "tokenizers",
    "ctranslate2",  # the recovery SLM's in-loop engines and its constrained decoding
    "llama-cpp-python",
    "xgrammar",
)

#: environment variables that change which kernels numpy, OpenBLAS or OpenMP run
NUMERIC_VARIABLES = (
    "NPY_DISABLE_CPU_FEATURES",
    "NPY_ENABLE_CPU_FEATURES",
    "OPENBLAS_CORETYPE",
    "OPENBLAS_NUM_THREADS",
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "MUJOCO_GL",
)

#: the lock files of the repository (hashed when the package runs from a checkout)
LOCK_FILES = ("requirements/base.txt", "requirements/dev.txt")


def package_versions() -> dict[str, str | None]:
    """The installed version of each of :data:`RESULT_PACKAGES` (``None``: not installed)."""
    versions: dict[str, str | None] = {}
    for name in RESULT_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def cpu_model() -> str:
    """The CPU's model name as the kernel reports it (``platform.processor()`` elsewhere)."""
    try:
        for line in Path("/proc/cpuinfo").read_text(errors="replace").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def numpy_simd() -> dict[str, list[str]]:
    """The SIMD extensions numpy was built for (``baseline``) and those it found and
    dispatches to at run time (``found``); ``NPY_DISABLE_CPU_FEATURES`` removes from the
    latter."""
    import numpy as np

    config = np.show_config(mode="dicts") or {}
    simd = config.get("SIMD Extensions", {})
    return {key: list(simd.get(key, [])) for key in ("baseline", "found")}


def blas() -> dict[str, str | None]:
    """The BLAS numpy was built against (name and version from ``numpy.show_config``)."""
    import numpy as np

    config = np.show_config(mode="dicts") or {}
    info = config.get("Build Dependencies", {}).get("blas", {})
    return {"name": info.get("name"), "version": info.get("version")}


def lock_digests(root: Path | None = None) -> dict[str, str]:
    """sha256 (first 16 hex digits) of each lock file found in the checkout ``root``."""
    root = root or Path(__file__).resolve().parents[2]
    digests = {}
    for name in LOCK_FILES:
        path = root / name
        if path.is_file():
            digests[name] = hashlib.sha256(path.read_bytes()).hexdigest()[:16]
    return digests


@cache
def environment() -> dict[str, Any]:
    """Everything above, as the manifest records it."""
    return {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpu": cpu_model(),
        "cpu_count": os.cpu_count(),
        "numpy_simd": numpy_simd(),
        "blas": blas(),
        "packages": package_versions(),
        "variables": {name: os.environ[name] for name in NUMERIC_VARIABLES if name in os.environ},
        "locks": lock_digests(),
    }


#: the parts of :func:`environment` that decide whether results are bit for bit equal
FINGERPRINT_KEYS = ("python", "cpu", "numpy_simd", "blas", "packages", "variables")


def _decisive(env: dict[str, Any]) -> dict[str, Any]:
    """The parts of ``env`` a simulator result depends on: :data:`FINGERPRINT_KEYS`, with the
    packages cut to :data:`SIMULATOR_PACKAGES` (an ML extra installed beside the simulator
    changes no result of ``gocfdr run``)."""
    parts = {k: env.get(k) for k in FINGERPRINT_KEYS}
    packages = parts.get("packages") or {}
    parts["packages"] = {name: packages.get(name) for name in SIMULATOR_PACKAGES}
    return parts


def fingerprint(env: dict[str, Any]) -> str:
    """A short hash of the parts of ``env`` that results depend on (:func:`_decisive`):
    same fingerprint, same machine kind and same simulator packages."""
    blob = json.dumps(_decisive(env), sort_keys=True).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def differences(before: dict[str, Any] | None, after: dict[str, Any] | None) -> list[str]:
    """What differs between two recorded environments, one short phrase per difference
    (``[]`` when the fingerprints agree; one phrase when either side recorded none)."""
    if not before or not after:
        return ["one of the runs records no environment (made before manifests held it)"]
    found = []
    before, after = _decisive(before), _decisive(after)
    for key in FINGERPRINT_KEYS:
        old, new = before.get(key), after.get(key)
        if old == new:
            continue
        if isinstance(old, dict) and isinstance(new, dict):
            for name in sorted(set(old) | set(new)):
                was, now = old.get(name), new.get(name)
                if was != now:
                    found.append(f"{key}.{name}: {_short(was)} -> {_short(now)}")
        else:
            found.append(f"{key}: {_short(old)} -> {_short(new)}")
    return found


def _short(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, str) else value
    return text if len(text) <= 80 else text[:77] + "..."


ENVIRONMENT_HEADING = "## Environment"
"""The heading of a report's closing section (:func:`summary_lines`): provenance, not
results, so ``gocfdr diff`` leaves it out of the comparison."""


def summary_lines(env: dict[str, Any] | None) -> list[str]:
    """A few lines for a report: CPU, SIMD level, BLAS, the packages and the variables."""
    if not env:
        return ["No environment recorded (the run predates environment manifests)."]
    simd = env.get("numpy_simd", {})
    packages = ", ".join(f"{k} {v}" for k, v in env.get("packages", {}).items() if v)
    variables = ", ".join(f"{k}={v}" for k, v in env.get("variables", {}).items()) or "none"
    blas_info = env.get("blas", {})
    return [
        f"- CPU: {env.get('cpu')} ({env.get('cpu_count')} cores), {env.get('platform')}",
        f"- numpy SIMD dispatch: {' '.join(simd.get('found', [])) or 'baseline only'} "
        f"(baseline {' '.join(simd.get('baseline', []))})",
        f"- BLAS: {blas_info.get('name')} {blas_info.get('version')}",
        f"- Python {env.get('python')}; {packages}",
        f"- numerical environment variables: {variables}",
        f"- fingerprint: `{fingerprint(env)}`",
    ]
