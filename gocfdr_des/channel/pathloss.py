"""Large-scale path loss: 3GPP TR 38.901 Table 7.4.1-1 (InF) and free space.

The InF coefficients live in ``channel/data/tr38901_inf.json`` (the standard's table as
data); each model is ``PL = a + b log10(d_3D / 1 m) + c log10(f_c / 1 GHz)`` in dB, and an
NLOS model's final value is the maximum of its own term and the models listed in
``max_with`` (InF-DL: max of own, LOS and InF-SL).
"""

from __future__ import annotations

import difflib
import json
import math
from dataclasses import dataclass
from functools import cache
from importlib import resources

from gocfdr_des.errors import ScenarioError

SPEED_OF_LIGHT_M_PER_S = 299_792_458.0


@dataclass(frozen=True)
class LogDistanceTerm:
    """One row of TR 38.901 Table 7.4.1-1: ``a + b log10(d) + c log10(fc_GHz)`` in dB."""

    name: str
    description: str
    intercept_db: float
    distance_slope_db: float
    frequency_slope_db: float
    max_with: tuple[str, ...]
    sigma_sf_db: float

    def own_db(self, distance_m: float, carrier_ghz: float) -> float:
        return (
            self.intercept_db
            + self.distance_slope_db * math.log10(distance_m)
            + self.frequency_slope_db * math.log10(carrier_ghz)
        )


@cache
def _table() -> dict:
    text = resources.files("gocfdr_des.channel").joinpath("data/tr38901_inf.json").read_text()
    return json.loads(text)


@cache
def _terms() -> dict[str, LogDistanceTerm]:
    table = _table()
    return {
        name: LogDistanceTerm(
            name=name,
            description=row["description"],
            intercept_db=row["intercept_db"],
            distance_slope_db=row["distance_slope_db"],
            frequency_slope_db=row["frequency_slope_db"],
            max_with=tuple(row["max_with"]),
            sigma_sf_db=row["sigma_sf_db"],
        )
        for name, row in table["models"].items()
    }


def model_names() -> list[str]:
    """Names accepted by :func:`path_loss_db`."""
    return [*_terms(), "free_space"]


def check_model_name(model: str, *, path: str = "") -> str:
    """Return ``model`` if known, else raise with a "did you mean" hint."""
    names = model_names()
    if model in names:
        return model
    hint = difflib.get_close_matches(str(model), names, n=1)
    suggestion = f"; did you mean '{hint[0]}'?" if hint else ""
    raise ScenarioError(
        f"unknown path-loss model {model!r} (known: {', '.join(names)}){suggestion}", path=path
    )


def shadow_fading_sigma_db(model: str) -> float:
    """Shadow-fading standard deviation sigma_SF of ``model`` (TR 38.901 Table 7.4.1-1)."""
    check_model_name(model)
    return 0.0 if model == "free_space" else _terms()[model].sigma_sf_db


def free_space_path_loss_db(distance_m: float, carrier_hz: float) -> float:
    """Friis free-space path loss ``20 log10(4 pi d f / c)`` in dB."""
    return 20.0 * math.log10(4.0 * math.pi * distance_m * carrier_hz / SPEED_OF_LIGHT_M_PER_S)


def path_loss_db(
    model: str, distance_m: float, carrier_hz: float, *, check_validity: bool = True
) -> float:
    """Path loss in dB of ``model`` at 3D distance ``distance_m`` and carrier ``carrier_hz``.

    ``model`` is one of :func:`model_names`: ``inf_los``, ``inf_sl``, ``inf_dl``, ``inf_sh``,
    ``inf_dh`` (TR 38.901 Table 7.4.1-1, NLOS ones with the standard's max()),
    ``inf_dl_own`` (the paper's bare InF-DL term, Sec. III-D), or ``free_space``.
    With ``check_validity`` the InF models reject distances outside 1-600 m and carriers
    outside 0.5-100 GHz, the table's stated range.
    """
    check_model_name(model)
    if not distance_m > 0:
        raise ScenarioError(f"distance {distance_m!r} m must be > 0")
    if not carrier_hz > 0:
        raise ScenarioError(f"carrier frequency {carrier_hz!r} Hz must be > 0")
    if model == "free_space":
        return free_space_path_loss_db(distance_m, carrier_hz)
    carrier_ghz = carrier_hz / 1e9
    if check_validity:
        validity = _table()["validity"]
        d_lo, d_hi = validity["distance_m"]
        f_lo, f_hi = validity["carrier_ghz"]
        if not d_lo <= distance_m <= d_hi:
            raise ScenarioError(
                f"distance {distance_m:g} m is outside the {d_lo:g}-{d_hi:g} m validity range of "
                f"TR 38.901 Table 7.4.1-1 ({model}); set check_validity: false to extrapolate"
            )
        if not f_lo <= carrier_ghz <= f_hi:
            raise ScenarioError(
                f"carrier {carrier_ghz:g} GHz is outside the {f_lo:g}-{f_hi:g} GHz validity range "
                f"of TR 38.901 ({model}); set check_validity: false to extrapolate"
            )
    terms = _terms()
    term = terms[model]
    return max(
        [term.own_db(distance_m, carrier_ghz)]
        + [terms[other].own_db(distance_m, carrier_ghz) for other in term.max_with]
    )
