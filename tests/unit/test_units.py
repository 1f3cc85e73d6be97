from __future__ import annotations

import pytest

from gocfdr_des import units
from gocfdr_des.errors import ScenarioError


@pytest.mark.parametrize(
    ("value", "dimension", "expected"),
    [
        ("24 MHz", "frequency", 24e6),
        ("3.5 GHz", "frequency", 3.5e9),
        (1e6, "frequency", 1e6),
        ("50 m", "length", 50.0),
        ("0.05 km", "length", 50.0),
        ("30.81 ms", "time", 0.03081),
        ("1 us", "time", 1e-6),
        ("1 MB", "information", 1e6),
        ("8 bit", "information", 1.0),
    ],
)
def test_to_canonical(value, dimension, expected) -> None:
    assert units.to_canonical(value, dimension) == pytest.approx(expected)


def test_wrong_dimension_names_both() -> None:
    with pytest.raises(ScenarioError, match=r"'50 m' has units of \[length\], expected frequency"):
        units.to_canonical("50 m", "frequency", path="channel.uplink.bandwidth")


def test_unreadable_quantity() -> None:
    with pytest.raises(ScenarioError, match="cannot read 'fast'"):
        units.to_canonical("fast", "time")


@pytest.mark.parametrize(
    ("value", "expected"),
    [("24 dBm", 24.0), ("-6 dBW", 24.0), ("1 W", 30.0), ("0.25 W", 23.9794), (24, 24.0)],
)
def test_power_dbm(value, expected) -> None:
    assert units.power_dbm(value) == pytest.approx(expected, abs=1e-4)


def test_psd_and_ratio() -> None:
    assert units.psd_dbm_per_hz("-174 dBm/Hz") == -174.0
    assert units.psd_dbm_per_hz("-204 dBW/Hz") == -174.0
    assert units.ratio_db("7 dB") == 7.0
    with pytest.raises(ScenarioError):
        units.psd_dbm_per_hz("-174 dBm")
    with pytest.raises(ScenarioError):
        units.power_dbm("7 dB")
    with pytest.raises(ScenarioError):
        units.power_dbm("0 W")


def test_split_and_convert() -> None:
    assert units.split_magnitude_unit("1 MHz") == (1.0, "MHz")
    assert units.convert_magnitude("1 GHz", "MHz") == pytest.approx(1000.0)
    assert units.split_magnitude_unit("24 dBm") == (24.0, "dBm")
