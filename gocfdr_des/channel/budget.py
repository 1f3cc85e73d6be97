"""Link budget at the mean SNR (paper Sec. III-D).

``h = E[g] / 10^(PL/10)``, ``SNR = P h / sigma^2`` with thermal noise that scales with the
bandwidth, ``sigma^2 = N0 + 10 log10(B) + NF`` (dBm; N0 = -174 dBm/Hz at 290 K), and the
Shannon rate ``R = B log2(1 + SNR)``, so a payload of ``Psi`` bits takes ``Psi / R``.
The paper's Table I states -114 dBm at 1 MHz, which is this noise with NF = 0 dB.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Protocol

from gocfdr_des.channel.fading import NakagamiPowerGain
from gocfdr_des.channel.pathloss import path_loss_db

BITS_PER_BYTE = 8


def noise_power_dbm(
    bandwidth_hz: float, noise_psd_dbm_per_hz: float = -174.0, noise_figure_db: float = 0.0
) -> float:
    """Noise power ``N0 + 10 log10(B) + NF`` in dBm."""
    if not bandwidth_hz > 0:
        raise ValueError(f"bandwidth {bandwidth_hz!r} Hz must be > 0")
    return noise_psd_dbm_per_hz + 10.0 * math.log10(bandwidth_hz) + noise_figure_db


def shannon_rate_bps(bandwidth_hz: float, snr_linear: float) -> float:
    """Shannon capacity ``B log2(1 + SNR)`` in bit/s (paper Sec. III-D, t_com).

    Evaluated as ``B log1p(SNR) / ln 2`` so that low-SNR, wide-band links keep their
    precision (and the rate stays increasing in ``B``).
    """
    return bandwidth_hz * math.log1p(snr_linear) / math.log(2.0)


def db_to_linear(value_db: float) -> float:
    return 10.0 ** (value_db / 10.0)


@dataclass(frozen=True)
class LinkBudgetPoint:
    """The link budget of one bandwidth; every field carries its unit."""

    bandwidth_hz: float
    carrier_hz: float
    distance_m: float
    path_loss_model: str
    path_loss_db: float
    mean_fading_gain: float
    channel_gain_db: float
    tx_power_dbm: float
    noise_power_dbm: float
    rx_power_dbm: float
    snr_db: float
    spectral_efficiency_bps_per_hz: float
    rate_bps: float

    def transfer_time_s(self, payload_bytes: float) -> float:
        return payload_bytes * BITS_PER_BYTE / self.rate_bps

    def as_dict(self) -> dict[str, float | str]:
        return asdict(self)


@dataclass(frozen=True)
class LinkBudget:
    """A radio link's large-scale budget; :meth:`at` evaluates it at one bandwidth."""

    carrier_hz: float
    distance_m: float
    tx_power_dbm: float
    path_loss_model: str = "inf_dl_own"
    noise_psd_dbm_per_hz: float = -174.0
    noise_figure_db: float = 0.0
    fading: NakagamiPowerGain = field(default_factory=NakagamiPowerGain)
    check_validity: bool = True

    @property
    def path_loss_db(self) -> float:
        return path_loss_db(
            self.path_loss_model,
            self.distance_m,
            self.carrier_hz,
            check_validity=self.check_validity,
        )

    @property
    def channel_gain_db(self) -> float:
        """``10 log10 h`` with ``h = E[g] / 10^(PL/10)``."""
        return 10.0 * math.log10(self.fading.mean) - self.path_loss_db

    def snr_linear(self, bandwidth_hz: float) -> float:
        """Mean SNR ``P h / sigma^2`` (linear)."""
        noise_dbm = noise_power_dbm(bandwidth_hz, self.noise_psd_dbm_per_hz, self.noise_figure_db)
        return db_to_linear(self.tx_power_dbm + self.channel_gain_db - noise_dbm)

    def rate_bps(self, bandwidth_hz: float) -> float:
        """Shannon rate at the mean SNR, bit/s."""
        return shannon_rate_bps(bandwidth_hz, self.snr_linear(bandwidth_hz))

    def transfer_time_s(self, payload_bytes: float, bandwidth_hz: float) -> float:
        """``t_com = Psi / (B log2(1 + SNR))`` for a payload in bytes."""
        return payload_bytes * BITS_PER_BYTE / self.rate_bps(bandwidth_hz)

    def at(self, bandwidth_hz: float) -> LinkBudgetPoint:
        noise_dbm = noise_power_dbm(bandwidth_hz, self.noise_psd_dbm_per_hz, self.noise_figure_db)
        gain_db = self.channel_gain_db
        rx_dbm = self.tx_power_dbm + gain_db
        snr_db = rx_dbm - noise_dbm
        spectral = math.log1p(db_to_linear(snr_db)) / math.log(2.0)
        return LinkBudgetPoint(
            bandwidth_hz=bandwidth_hz,
            carrier_hz=self.carrier_hz,
            distance_m=self.distance_m,
            path_loss_model=self.path_loss_model,
            path_loss_db=self.path_loss_db,
            mean_fading_gain=self.fading.mean,
            channel_gain_db=gain_db,
            tx_power_dbm=self.tx_power_dbm,
            noise_power_dbm=noise_dbm,
            rx_power_dbm=rx_dbm,
            snr_db=snr_db,
            spectral_efficiency_bps_per_hz=spectral,
            rate_bps=bandwidth_hz * spectral,
        )


class FadingSettings(Protocol):
    """Nakagami-m shape and spread of a link (Sec. III-D)."""

    m: float
    omega: float


class LinkSettings(Protocol):
    """What :func:`link_budget` reads of a link: the scenario's ``channel.uplink`` or
    ``channel.downlink`` section (``scenario.schema.LinkConfig``) has these fields; the
    channel models sit below the scenario schema and do not import it."""

    carrier_hz: float
    distance_m: float
    tx_power_dbm: float
    path_loss: str
    noise_psd_dbm_per_hz: float
    noise_figure_db: float
    fading: FadingSettings
    check_validity: bool


def link_budget(config: LinkSettings) -> LinkBudget:
    """The :class:`LinkBudget` of a validated scenario link section (``channel.uplink`` or
    ``channel.downlink``)."""
    return LinkBudget(
        carrier_hz=config.carrier_hz,
        distance_m=config.distance_m,
        tx_power_dbm=config.tx_power_dbm,
        path_loss_model=config.path_loss,
        noise_psd_dbm_per_hz=config.noise_psd_dbm_per_hz,
        noise_figure_db=config.noise_figure_db,
        fading=NakagamiPowerGain(config.fading.m, config.fading.omega),
        check_validity=config.check_validity,
    )
