"""Annotated pydantic field types for physical quantities (values accept units).

A quantity is one number and one unit (``'24 MHz'``) or a bare number in the canonical unit;
arithmetic, extra words, NaN and infinity are refused (rules in :mod:`gocfdr_des.units`).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BeforeValidator, WithJsonSchema

from gocfdr_des import units


def _quantity(dimension: str, example: str) -> object:
    def parse(value: object) -> float:
        return units.to_canonical(value, dimension)

    unit = units.CANONICAL_UNITS[dimension]
    schema = {
        "anyOf": [{"type": "number"}, {"type": "string"}],
        "description": f"{dimension} quantity: one number and one unit, e.g. '{example}', "
        f"or a bare number in {unit}; finite, no arithmetic",
    }
    return Annotated[float, BeforeValidator(parse), WithJsonSchema(schema)]


FrequencyHz = _quantity("frequency", "3.5 GHz")
LengthM = _quantity("length", "50 m")
DurationS = _quantity("time", "30.81 ms")

PowerDbm = Annotated[
    float,
    BeforeValidator(units.power_dbm),
    WithJsonSchema(
        {
            "anyOf": [{"type": "number"}, {"type": "string"}],
            "description": "power, e.g. '24 dBm' or '0.25 W'; a bare number is in dBm",
        }
    ),
]
PsdDbmPerHz = Annotated[
    float,
    BeforeValidator(units.psd_dbm_per_hz),
    WithJsonSchema(
        {
            "anyOf": [{"type": "number"}, {"type": "string"}],
            "description": "noise power spectral density, e.g. '-174 dBm/Hz'",
        }
    ),
]
RatioDb = Annotated[
    float,
    BeforeValidator(units.ratio_db),
    WithJsonSchema(
        {
            "anyOf": [{"type": "number"}, {"type": "string"}],
            "description": "ratio in dB, e.g. '7 dB'",
        }
    ),
]
