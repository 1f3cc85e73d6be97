"""A shared radio link that owns its transfers: fading in time, bandwidth sharing, outage.

The link serves its active transfers as a fluid: between events every transfer ``i`` gets a
constant rate, and events are coherence-block boundaries, arrivals, completions and
bandwidth changes. With ``n`` active transfers and available bandwidth ``B``:

- OFDMA (equal share): ``r_i = (B/n) log2(1 + SNR_i(B/n) g_i)``; a UE puts all its power in
  its share, so ``SNR_i(b) = P h_i / (N0 b NF)``.
- TDMA (round-robin slots, slot << T_c, taken as a fluid time share):
  ``r_i = (1/n) B log2(1 + SNR_i(B) g_i)``.
- Adaptive rate: the Shannon rate of the block (above). Fixed rate ``R`` bit/s/Hz: the block
  carries ``R`` per Hz of the share if ``log2(1 + SNR g) >= R``, else nothing (outage) and the
  transfer waits for a better block.

A block carries ``B T_c log2(1 + SNR g)`` bits (Sec. III-D per block); a transfer spans as
many blocks as it needs. Without block fading (``gains is None``) ``g = E[g] = Omega``, the
paper's static channel, and a lone transfer takes exactly ``Psi / (B log2(1 + SNR))``.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import dataclass, field

import simpy

from gocfdr_des.channel.bandwidth_profile import BandwidthProfile
from gocfdr_des.channel.block_fading import BlockFadingGains
from gocfdr_des.channel.budget import LinkBudget

_LN2 = math.log(2.0)


@dataclass(frozen=True)
class TransferRecord:
    """One finished transfer: requested at ``request_s``, on air from ``start_s`` to ``end_s``."""

    payload_bytes: float
    request_s: float
    start_s: float
    end_s: float


@dataclass
class Radio:
    """One transmitter on the link: its budget, shadowing draw and fading gains."""

    name: str
    budget: LinkBudget
    shadowing_db: float = 0.0
    gains: BlockFadingGains | None = None
    blocks_served: int = 0
    blocks_in_outage: int = 0
    snr_1hz_linear: float = field(init=False)
    _last_block: int = field(default=-1, init=False, repr=False)

    def __post_init__(self) -> None:
        # SNR of the whole received power against the noise in 1 Hz, without fading:
        # SNR(b) = snr_1hz * g / b
        self.snr_1hz_linear = (
            self.budget.snr_linear(1.0) * 10 ** (self.shadowing_db / 10) / (self.budget.fading.mean)
        )

    def gain_at(self, time_s: float) -> float:
        return self.budget.fading.mean if self.gains is None else self.gains.gain_at(time_s)

    def count_block(self, time_s: float, in_outage: bool) -> None:
        """Count each coherence block this radio transmits in once (for outage statistics)."""
        if self.gains is None:
            return
        block = self.gains.block_index(time_s)
        if block != self._last_block:
            self._last_block = block
            self.blocks_served += 1
            self.blocks_in_outage += in_outage


@dataclass
class _Active:
    radio: Radio
    remaining_bits: float
    payload_bits: float
    request_s: float
    done: simpy.Event
    rate_bps: float = 0.0


class SharedLink:
    """The uplink (or downlink) of a cell; every transfer on it is its business."""

    def __init__(
        self,
        env: simpy.Environment,
        bandwidth: BandwidthProfile,
        *,
        name: str = "uplink",
        access: str = "ofdma",
        rate_mode: str = "adaptive",
        target_spectral_efficiency: float | None = None,
    ):
        if access not in ("ofdma", "tdma"):
            raise ValueError(f"access {access!r} must be 'ofdma' or 'tdma'")
        if rate_mode not in ("adaptive", "fixed"):
            raise ValueError(f"rate mode {rate_mode!r} must be 'adaptive' or 'fixed'")
        if rate_mode == "fixed" and not (target_spectral_efficiency or 0) > 0:
            raise ValueError("fixed-rate mode needs a target spectral efficiency > 0 bit/s/Hz")
        self.env = env
        self.name = name
        self.bandwidth = bandwidth
        self.access = access
        self.rate_mode = rate_mode
        self.target_se = target_spectral_efficiency or 0.0
        self._active: list[_Active] = []
        self._wake: simpy.Event = env.event()
        self._server = env.process(self._serve())

    # -- public ------------------------------------------------------------------------
    def transfer(
        self, radio: Radio, payload_bytes: float
    ) -> Generator[simpy.Event, object, TransferRecord]:
        """SimPy process body: the transfer joins the link at once and ends when delivered."""
        request_s = self.env.now
        bits = float(payload_bytes) * 8.0
        if bits <= 0:
            return TransferRecord(payload_bytes, request_s, request_s, request_s)
        done = self.env.event()
        self._active.append(_Active(radio, bits, bits, request_s, done))
        if not self._wake.triggered:
            self._wake.succeed()
        yield done
        return TransferRecord(payload_bytes, request_s, request_s, self.env.now)

    @property
    def active_transfers(self) -> int:
        return len(self._active)

    # -- rates -------------------------------------------------------------------------
    def _rate_bps(self, radio: Radio, n: int, bandwidth_hz: float, now: float) -> float:
        gain = radio.gain_at(now)
        if self.access == "ofdma":
            share_hz, time_share = bandwidth_hz / n, 1.0
        else:
            share_hz, time_share = bandwidth_hz, 1.0 / n
        snr = radio.snr_1hz_linear * gain / share_hz
        spectral = math.log1p(snr) / _LN2
        if self.rate_mode == "fixed":
            spectral = self.target_se if spectral >= self.target_se else 0.0
        return time_share * share_hz * spectral

    def _next_block_s(self, now: float) -> float:
        ends = [a.radio.gains.block_end_s(now) for a in self._active if a.radio.gains is not None]
        return min(ends, default=math.inf)

    # -- the fluid server ----------------------------------------------------------------
    def _serve(self) -> Generator[simpy.Event, object, None]:
        env = self.env
        while True:
            if not self._active:
                self._wake = env.event()
                yield self._wake
            now = env.now
            self._wake = env.event()
            n = len(self._active)
            bandwidth_hz = self.bandwidth.value_at(now)
            for item in self._active:
                item.rate_bps = self._rate_bps(item.radio, n, bandwidth_hz, now)
                item.radio.count_block(now, item.rate_bps == 0.0)
            finish_s = [
                (a.remaining_bits / a.rate_bps if a.rate_bps > 0 else math.inf)
                for a in self._active
            ]
            horizon_s = min(self._next_block_s(now), self.bandwidth.next_change_s(now)) - now
            step_s = min(min(finish_s), horizon_s)
            if not math.isfinite(step_s):
                raise RuntimeError(f"link {self.name}: no transfer can progress (all rates zero)")
            timer = env.timeout(max(step_s, 0.0))
            yield timer | self._wake
            elapsed = env.now - now
            finished_by_timer = timer.processed or timer.triggered
            still = []
            for item, t_finish in zip(self._active, finish_s, strict=True):
                item.remaining_bits -= item.rate_bps * elapsed
                due = finished_by_timer and t_finish <= step_s * (1 + 1e-12)
                if due or item.remaining_bits <= item.payload_bits * 1e-12:
                    item.done.succeed()
                else:
                    still.append(item)
            self._active = still
