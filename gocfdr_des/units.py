"""Physical quantities from user input, via the `pint` units library.

Every user-facing quantity may be written with a unit (``"24 MHz"``, ``"50 m"``,
``"30.81 ms"``) or as a bare number in the field's canonical unit (Hz, m, s, W, bytes).
Power-like decibel quantities (``"24 dBm"``, ``"-174 dBm/Hz"``, ``"7 dB"``) are handled
here directly because pint's logarithmic units do not compose with ``/Hz``.

Rules (hostile input):

- A quantity is one number and at most one unit, nothing else: ``NUMBER [UNIT]`` where
  UNIT is unit names joined by ``/`` or ``*`` with optional small integer powers (``m/s``,
  ``m^2``, ``bit/s``). The grammar is checked with a regular expression before pint sees
  the unit, so arithmetic (``'50 m * 0 + 1 m'``), exponent towers (``'1 Hz * 10**10**10'``)
  and trailing tokens (``'24 MHz 3'``, ``'24 MHz=3'``) are refused, and quickly.
- A quantity string is at most :data:`MAX_QUANTITY_CHARS` characters.
- Every value, bare or with a unit, must be finite after conversion: NaN, infinity and
  overflow (``'1e400 Hz'``, ``'1e308 THz'``) are refused.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache

import pint

from gocfdr_des.errors import ScenarioError

_UREG = pint.UnitRegistry()

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_DB_RE = re.compile(rf"^\s*({_NUMBER})\s*(dBm|dBW|dB)\s*(/\s*Hz)?\s*$")
_UNIT_NAME = r"[A-Za-z_\u00b5\u03bc\u00b0\u2126%]+(?:\^[-+]?\d)?"
_UNIT = rf"{_UNIT_NAME}(?:\s*[/*]\s*{_UNIT_NAME})*"
_BARE_RE = re.compile(rf"^\s*{_NUMBER}\s*$")
#: the whole grammar of a quantity string: one number, then at most one unit expression
QUANTITY_RE = re.compile(rf"^\s*({_NUMBER})\s*({_UNIT})?\s*$")
#: longest quantity string accepted (``'10368000 byte'`` is 13)
MAX_QUANTITY_CHARS = 64

#: canonical unit of each dimension name used in the schema
CANONICAL_UNITS: dict[str, str] = {
    "frequency": "Hz",
    "length": "m",
    "time": "s",
    "power": "W",
    "information": "byte",
    "dimensionless": "",
}


@lru_cache(maxsize=1024)
def _unit(text: str) -> pint.Unit:
    return _UREG.Unit(text.replace("^", "**"))


@lru_cache(maxsize=1024)
def _factor(unit: str, canonical: str) -> float:
    """How many ``canonical`` units one ``unit`` is (the quantities here have no offset)."""
    return float(_UREG.Quantity(1.0, _unit(unit)).to(canonical).magnitude)


def finite(number: float, text: object, *, path: str = "") -> float:
    """``number`` if it is finite, else a :class:`ScenarioError` naming ``text``."""
    if not math.isfinite(number):
        raise ScenarioError(
            f"{_shown(text)} is not a finite number (NaN, infinity and overflow are refused)",
            path=path,
        )
    return number


def _shown(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _bare(value: int | float, *, path: str) -> float:
    try:
        return finite(float(value), value, path=path)
    except OverflowError:
        raise ScenarioError(f"{_shown(value)} is too large", path=path) from None


def parse_quantity(text: str, *, path: str = "") -> tuple[float, str]:
    """Split a quantity string into a finite magnitude and its unit text (may be empty),
    by the strict grammar :data:`QUANTITY_RE`; the unit is checked by pint."""
    if len(text) > MAX_QUANTITY_CHARS:
        raise ScenarioError(
            f"quantity {_shown(text)} is longer than {MAX_QUANTITY_CHARS} characters", path=path
        )
    match = QUANTITY_RE.match(text)
    if not match:
        raise ScenarioError(
            f"cannot read {_shown(text)} as a quantity: write one number and one unit, "
            "e.g. '24 MHz' (no arithmetic, no extra words)",
            path=path,
        )
    magnitude = finite(float(match.group(1)), text, path=path)
    unit = (match.group(2) or "").strip()
    if unit:
        try:
            _unit(unit)
        except Exception as exc:  # pint raises several unrelated exception types
            raise ScenarioError(
                f"unknown unit {_shown(unit)} in {_shown(text)} ({type(exc).__name__})", path=path
            ) from None
    return magnitude, unit


def to_canonical(value: object, dimension: str, *, path: str = "") -> float:
    """Convert ``value`` (a number or a string with a unit) to the canonical unit of ``dimension``.

    Raises :class:`ScenarioError` naming the value, the expected dimension and ``path``.
    """
    unit = CANONICAL_UNITS[dimension]
    if isinstance(value, bool):
        raise ScenarioError(f"expected a {dimension} quantity, got boolean {value!r}", path=path)
    if isinstance(value, int | float):
        return _bare(value, path=path)
    if not isinstance(value, str):
        raise ScenarioError(
            f"expected a {dimension} quantity such as '1 {unit or '1'}', got {_shown(value)}",
            path=path,
        )
    magnitude, own_unit = parse_quantity(value, path=path)
    if not own_unit:
        return magnitude
    try:
        converted = magnitude * _factor(own_unit, unit)
    except pint.DimensionalityError:
        dimensionality = _UREG.Quantity(1.0, _unit(own_unit)).dimensionality
        raise ScenarioError(
            f"{_shown(value)} has units of {dimensionality}, expected {dimension} "
            f"(convertible to {unit or 'a plain number'})",
            path=path,
        ) from None
    except OverflowError:
        converted = math.inf
    return finite(converted, value, path=path)


def _bare_number(value: object, *, path: str = "") -> float | None:
    """``value`` as a bare number (a number, or a string holding only one) in the caller's
    canonical unit, or ``None`` when it carries a unit."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return _bare(value, path=path)
    if isinstance(value, str) and _BARE_RE.match(value):
        return _bare(float(value), path=path)  # a bare number in a string: same unit
    return None


def power_dbm(value: object, *, path: str = "") -> float:
    """A power in dBm from ``"24 dBm"``, ``"-6 dBW"``, ``"0.25 W"`` or a bare number (dBm)."""
    bare = _bare_number(value, path=path)
    if bare is not None:
        return bare
    if isinstance(value, str):
        match = _DB_RE.match(value)
        if match:
            number, unit, per_hz = float(match.group(1)), match.group(2), match.group(3)
            finite(number, value, path=path)
            if per_hz or unit == "dB":
                raise ScenarioError(f"{value!r} is not a power; write e.g. '24 dBm'", path=path)
            return number + (30.0 if unit == "dBW" else 0.0)
    watts = to_canonical(value, "power", path=path)
    if watts <= 0:
        raise ScenarioError(f"power {value!r} must be > 0 W to express in dBm", path=path)
    return 10.0 * math.log10(watts) + 30.0


def psd_dbm_per_hz(value: object, *, path: str = "") -> float:
    """A power spectral density in dBm/Hz from ``"-174 dBm/Hz"`` or a bare number (dBm/Hz)."""
    bare = _bare_number(value, path=path)
    if bare is not None:
        return bare
    if isinstance(value, str):
        match = _DB_RE.match(value)
        if match and match.group(3) and match.group(2) in ("dBm", "dBW"):
            number = finite(float(match.group(1)), value, path=path)
            return number + (30.0 if match.group(2) == "dBW" else 0.0)
    raise ScenarioError(
        f"expected a noise density such as '-174 dBm/Hz', got {_shown(value)}", path=path
    )


def ratio_db(value: object, *, path: str = "") -> float:
    """A ratio in dB from ``"7 dB"`` or a bare number (dB)."""
    bare = _bare_number(value, path=path)
    if bare is not None:
        return bare
    if isinstance(value, str):
        match = _DB_RE.match(value)
        if match and match.group(2) == "dB" and not match.group(3):
            return finite(float(match.group(1)), value, path=path)
    raise ScenarioError(f"expected a ratio in dB such as '7 dB', got {_shown(value)}", path=path)


def split_magnitude_unit(value: object, *, path: str = "") -> tuple[float, str]:
    """Split ``"1 MHz"`` into ``(1.0, "MHz")``; bare numbers give an empty unit.

    Used by sweep ranges, which generate values in the unit of their start point.
    """
    if isinstance(value, int | float) and not isinstance(value, bool):
        return _bare(value, path=path), ""
    if isinstance(value, str):
        match = _DB_RE.match(value)
        if match:
            number = finite(float(match.group(1)), value, path=path)
            return number, match.group(2) + ("/Hz" if match.group(3) else "")
        magnitude, unit = parse_quantity(value, path=path)
        return magnitude, (f"{_unit(unit):~}" if unit else "")
    raise ScenarioError(f"expected a number or a quantity string, got {_shown(value)}", path=path)


def convert_magnitude(value: object, unit: str, *, path: str = "") -> float:
    """Express ``value`` in ``unit`` (used to bring a sweep's stop into its start's unit)."""
    magnitude, own_unit = split_magnitude_unit(value, path=path)
    if own_unit == unit or not own_unit or not unit:
        return magnitude
    if "dB" in own_unit or "dB" in unit:
        raise ScenarioError(f"{value!r} is in {own_unit}, expected {unit}", path=path)
    try:
        converted = float(_UREG.Quantity(magnitude, _unit(own_unit)).to(_unit(unit)).magnitude)
    except pint.DimensionalityError:
        raise ScenarioError(f"{_shown(value)} cannot be converted to {unit}", path=path) from None
    return finite(converted, value, path=path)
