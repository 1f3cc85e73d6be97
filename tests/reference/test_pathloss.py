"""Path loss against TR 38.901 Table 7.4.1-1 (coefficients typed here from the standard)."""

from __future__ import annotations

import math

import pytest

from gocfdr_des.channel import path_loss_db, shadow_fading_sigma_db
from gocfdr_des.errors import ScenarioError

LOG = math.log10


def los(d: float, f_ghz: float) -> float:
    return 31.84 + 21.50 * LOG(d) + 19.00 * LOG(f_ghz)


OWN = {
    "inf_sl": lambda d, f: 33.00 + 25.5 * LOG(d) + 20 * LOG(f),
    "inf_dl": lambda d, f: 18.6 + 35.7 * LOG(d) + 20 * LOG(f),
    "inf_sh": lambda d, f: 32.4 + 23.0 * LOG(d) + 20 * LOG(f),
    "inf_dh": lambda d, f: 33.63 + 21.9 * LOG(d) + 20 * LOG(f),
}


@pytest.mark.parametrize("d", [1.0, 10.0, 50.0, 123.0, 600.0])
@pytest.mark.parametrize("f_ghz", [0.5, 3.5, 28.0, 100.0])
def test_los_matches_table(d: float, f_ghz: float) -> None:
    assert path_loss_db("inf_los", d, f_ghz * 1e9) == pytest.approx(los(d, f_ghz), abs=1e-9)


@pytest.mark.parametrize("model", ["inf_sl", "inf_sh", "inf_dh"])
@pytest.mark.parametrize("d", [1.0, 10.0, 50.0, 600.0])
@pytest.mark.parametrize("f_ghz", [0.5, 3.5, 60.0])
def test_nlos_is_max_of_own_and_los(model: str, d: float, f_ghz: float) -> None:
    expected = max(OWN[model](d, f_ghz), los(d, f_ghz))
    assert path_loss_db(model, d, f_ghz * 1e9) == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize("d", [1.0, 5.0, 10.0, 25.0, 30.0, 50.0, 600.0])
def test_inf_dl_is_three_way_max(d: float) -> None:
    f = 3.5
    expected = max(OWN["inf_dl"](d, f), los(d, f), OWN["inf_sl"](d, f))
    assert path_loss_db("inf_dl", d, f * 1e9) == pytest.approx(expected, abs=1e-9)


def test_inf_dl_short_range_is_set_by_inf_sl() -> None:
    # below about 26 m the InF-SL term exceeds the bare InF-DL term at any carrier
    d, f = 10.0, 3.5
    assert OWN["inf_sl"](d, f) > OWN["inf_dl"](d, f) > 0
    assert path_loss_db("inf_dl", d, f * 1e9) == pytest.approx(OWN["inf_sl"](d, f))
    assert path_loss_db("inf_dl_own", d, f * 1e9) == pytest.approx(OWN["inf_dl"](d, f))


def test_paper_operating_point() -> None:
    # Table I: 50 m, 3.5 GHz -> 18.6 + 35.7 log10 50 + 20 log10 3.5 = 90.134 dB
    assert path_loss_db("inf_dl_own", 50.0, 3.5e9) == pytest.approx(90.1338, abs=1e-3)


def test_free_space_friis() -> None:
    # 20 log10(4 pi d f / c): 1 m at 1 GHz is 32.44 dB; +20 dB per decade of distance
    assert path_loss_db("free_space", 1.0, 1e9) == pytest.approx(32.44, abs=0.01)
    assert path_loss_db("free_space", 10.0, 1e9) - path_loss_db("free_space", 1.0, 1e9) == (
        pytest.approx(20.0)
    )


@pytest.mark.parametrize(
    ("model", "sigma"),
    [("inf_los", 4.3), ("inf_sl", 5.7), ("inf_dl", 7.2), ("inf_sh", 5.9), ("inf_dh", 4.0)],
)
def test_shadow_fading_sigma(model: str, sigma: float) -> None:
    assert shadow_fading_sigma_db(model) == sigma


@pytest.mark.parametrize(
    ("d", "f_hz", "fragment"),
    [
        (0.5, 3.5e9, "validity range"),
        (601.0, 3.5e9, "validity range"),
        (50.0, 0.4e9, "GHz"),
        (50.0, 101e9, "GHz"),
    ],
)
def test_validity_range_enforced(d: float, f_hz: float, fragment: str) -> None:
    with pytest.raises(ScenarioError, match=fragment):
        path_loss_db("inf_dl", d, f_hz)
    assert math.isfinite(path_loss_db("inf_dl", d, f_hz, check_validity=False))


def test_unknown_model_suggests() -> None:
    with pytest.raises(ScenarioError, match="did you mean 'inf_dl'"):
        path_loss_db("inf_dll", 50.0, 3.5e9)
