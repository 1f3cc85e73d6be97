"""Physical quantities from user input, via the `pint` units library.

Every user-facing quantity may be written with a unit (``"24 MHz"``, ``"50 m"``,
``"30.81 ms"``) or as a bare number in the field's canonical unit (Hz, m, s, W, bytes).
Power-like decibel quantities (``"24 dBm"``, ``"-174 dBm/Hz"``, ``"7 dB"``) are handled
here directly because pint's logarithmic units do not compose with ``/Hz``.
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

#: canonical unit of each dimension name used in the schema
CANONICAL_UNITS: dict[str, str] = {
    "frequency": "Hz",
    "length": "m",
    "time": "s",
    "power": "W",
    "information": "byte",
    "dimensionless": "",
}


@lru_cache(maxsize=4096)
def _parse(text: str) -> pint.Quantity:
    return _UREG.Quantity(text)


def to_canonical(value: object, dimension: str, *, path: str = "") -> float:
    """Convert ``value`` (a number or a string with a unit) to the canonical unit of ``dimension``.

    Raises :class:`ScenarioError` naming the value, the expected dimension and ``path``.
    """
    unit = CANONICAL_UNITS[dimension]
    if isinstance(value, bool):
        raise ScenarioError(f"expected a {dimension} quantity, got boolean {value!r}", path=path)
    if isinstance(value, int | float):
        return float(value)
    if not isinstance(value, str):
        raise ScenarioError(
            f"expected a {dimension} quantity such as '1 {unit or '1'}', got {value!r}", path=path
        )
    try:
        quantity = _parse(value.strip())
    except Exception as exc:  # pint raises several unrelated exception types
        raise ScenarioError(
            f"cannot read {value!r} as a {dimension} quantity ({type(exc).__name__}: {exc})",
            path=path,
        ) from None
    if not isinstance(quantity, pint.Quantity):
        return float(quantity)
    try:
        return float(quantity.to(unit).magnitude) if unit else float(quantity.to("").magnitude)
    except pint.DimensionalityError:
        raise ScenarioError(
            f"{value!r} has units of {quantity.dimensionality}, expected {dimension} "
            f"(convertible to {unit or 'a plain number'})",
            path=path,
        ) from None


def power_dbm(value: object, *, path: str = "") -> float:
    """A power in dBm from ``"24 dBm"``, ``"-6 dBW"``, ``"0.25 W"`` or a bare number (dBm)."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, str):
        match = _DB_RE.match(value)
        if match:
            number, unit, per_hz = float(match.group(1)), match.group(2), match.group(3)
            if per_hz or unit == "dB":
                raise ScenarioError(f"{value!r} is not a power; write e.g. '24 dBm'", path=path)
            return number + (30.0 if unit == "dBW" else 0.0)
    watts = to_canonical(value, "power", path=path)
    if watts <= 0:
        raise ScenarioError(f"power {value!r} must be > 0 W to express in dBm", path=path)
    return 10.0 * math.log10(watts) + 30.0


def psd_dbm_per_hz(value: object, *, path: str = "") -> float:
    """A power spectral density in dBm/Hz from ``"-174 dBm/Hz"`` or a bare number (dBm/Hz)."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, str):
        match = _DB_RE.match(value)
        if match and match.group(3) and match.group(2) in ("dBm", "dBW"):
            return float(match.group(1)) + (30.0 if match.group(2) == "dBW" else 0.0)
    raise ScenarioError(f"expected a noise density such as '-174 dBm/Hz', got {value!r}", path=path)


def ratio_db(value: object, *, path: str = "") -> float:
    """A ratio in dB from ``"7 dB"`` or a bare number (dB)."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, str):
        match = _DB_RE.match(value)
        if match and match.group(2) == "dB" and not match.group(3):
            return float(match.group(1))
    raise ScenarioError(f"expected a ratio in dB such as '7 dB', got {value!r}", path=path)


def split_magnitude_unit(value: object, *, path: str = "") -> tuple[float, str]:
    """Split ``"1 MHz"`` into ``(1.0, "MHz")``; bare numbers give an empty unit.

    Used by sweep ranges, which generate values in the unit of their start point.
    """
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value), ""
    if isinstance(value, str):
        match = _DB_RE.match(value)
        if match:
            return float(match.group(1)), match.group(2) + ("/Hz" if match.group(3) else "")
        try:
            quantity = _parse(value.strip())
        except Exception:
            raise ScenarioError(f"cannot read {value!r} as a quantity", path=path) from None
        if isinstance(quantity, pint.Quantity):
            return float(quantity.magnitude), f"{quantity.units:~}"
        return float(quantity), ""
    raise ScenarioError(f"expected a number or a quantity string, got {value!r}", path=path)


def convert_magnitude(value: object, unit: str, *, path: str = "") -> float:
    """Express ``value`` in ``unit`` (used to bring a sweep's stop into its start's unit)."""
    magnitude, own_unit = split_magnitude_unit(value, path=path)
    if own_unit == unit or not own_unit or not unit:
        return magnitude
    if "dB" in own_unit or "dB" in unit:
        raise ScenarioError(f"{value!r} is in {own_unit}, expected {unit}", path=path)
    try:
        return float(_UREG.Quantity(magnitude, own_unit).to(unit).magnitude)
    except pint.DimensionalityError:
        raise ScenarioError(f"{value!r} cannot be converted to {unit}", path=path) from None
