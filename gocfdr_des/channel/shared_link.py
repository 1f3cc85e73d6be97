"""A shared radio link that owns its transfers: fading in time, bandwidth sharing, outage.

The link serves its active transfers as a fluid: between events every transfer ``i`` gets a
constant rate, and events are coherence-block boundaries, arrivals, completions and
bandwidth changes. With ``n`` active transfers and available bandwidth ``B``:

- OFDMA (equal share among the ``n`` transmitting radios): ``r_i = (B/n) log2(1 + SNR_i(B/n)
  g_i)``; a UE puts all its power in its share, so ``SNR_i(b) = P h_i / (N0 b NF)``.
- TDMA (round-robin slots among the radios, slot << T_c, taken as a fluid time share):
  ``r_i = (1/n) B log2(1 + SNR_i(B) g_i)``.
- A radio with several transfers in flight splits its rate equally among them.
- Adaptive rate: the Shannon rate of the block (above). Fixed rate ``R`` bit/s/Hz: the block
  carries ``R`` per Hz of the share if ``log2(1 + SNR g) >= R``, else nothing (outage) and the
  transfer waits for a better block.

A block carries ``B T_c log2(1 + SNR g)`` bits (Sec. III-D per block); a transfer spans as
many blocks as it needs. Without block fading (``gains is None``) ``g = E[g] = Omega``, the
paper's static channel, and a lone transfer takes exactly ``Psi / (B log2(1 + SNR))``.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Generator
from dataclasses import dataclass, field

import numpy as np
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
    """One transmitter on the link: its budget, shadowing and fading gains.

    ``shadowing_db`` is the shadowing's gain on the received power (and SNR) in dB: the
    negated log-normal draw that adds to the path loss (:func:`gocfdr_des.sim.wiring.ue_radio`).
    """

    name: str
    budget: LinkBudget
    shadowing_db: float = 0.0
    gains: BlockFadingGains | None = None
    blocks_served: int = 0
    blocks_in_outage: int = 0
    snr_1hz_linear: float = field(init=False)
    last_block: int = field(default=-1, init=False, repr=False)

    def __post_init__(self) -> None:
        # SNR of the whole received power against the noise in 1 Hz, without fading:
        # SNR(b) = snr_1hz * g / b
        self.snr_1hz_linear = (
            self.budget.snr_linear(1.0) * 10 ** (self.shadowing_db / 10) / (self.budget.fading.mean)
        )

    def gain_at(self, time_s: float) -> float:
        return self.budget.fading.mean if self.gains is None else self.gains.gain_at(time_s)


class _FirstOf:
    """Callback that triggers ``event`` when the first of the events it is attached to fires.

    The fluid server waits for the end of an epoch: its timeout or a new arrival, whichever
    comes first. ``timeout | wake`` (a SimPy ``Condition``) would do it with a condition
    object, two check callbacks and a value built per epoch; this triggers one plain event
    from the same callback, at the same point of the event order (the first of the two to
    be processed schedules it), so every event keeps its place.
    """

    __slots__ = ("event",)

    def __init__(self, event: simpy.Event):
        self.event = event

    def __call__(self, _fired: simpy.Event) -> None:
        if not self.event.triggered:
            self.event.succeed()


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
        # a constant bandwidth: its value (value_at and next_change_s are then trivial)
        self._constant_hz = bandwidth.values_hz[0] if bandwidth.is_constant else None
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

    def _shares(
        self, serving: list[_Active], bandwidth_hz: float
    ) -> tuple[float, float, list[float]]:
        """Band and time share per radio, and each transfer's part of its radio's rate.

        The band (OFDMA) or the airtime (TDMA) is divided among the distinct transmitting
        radios; a radio with several transfers in flight splits its rate equally among them
        (so a UE never gets more than one share, nor more than its power).
        """
        if len(serving) == 1:  # the common case: the same values without the count
            if self.access == "ofdma":
                return bandwidth_hz / 1, 1.0, [1.0 / 1]
            return bandwidth_hz, 1.0 / 1, [1.0 / 1]
        counts: dict[int, int] = {}
        for item in serving:
            counts[id(item.radio)] = counts.get(id(item.radio), 0) + 1
        radios = len(counts)
        if self.access == "ofdma":
            share_hz, time_share = bandwidth_hz / radios, 1.0
        else:
            share_hz, time_share = bandwidth_hz, 1.0 / radios
        return share_hz, time_share, [1.0 / counts[id(item.radio)] for item in serving]

    # -- rates -------------------------------------------------------------------------
    def _spectral(self, snr: np.ndarray) -> np.ndarray:
        spectral = np.log1p(snr) / _LN2
        if self.rate_mode == "fixed":
            spectral = np.where(spectral >= self.target_se, self.target_se, 0.0)
        return spectral

    def _epoch(self, now: float) -> tuple[np.ndarray, np.ndarray, int | None]:
        """Rates of every active transfer over the coming blocks.

        Returns ``edges`` (block boundaries from ``now``; the last is the epoch's end),
        ``rates`` (transfers x blocks, bit/s) and the index of the first block (or None
        when no radio fades). Rates are constant within a block because the active set and
        the bandwidth are, until the next event.
        """
        bandwidth_hz = self.bandwidth.value_at(now)
        t_change = self.bandwidth.next_change_s(now)
        share_hz, time_share, splits = self._shares(self._active, bandwidth_hz)
        split = np.asarray(splits)
        snr_1hz = np.array([a.radio.snr_1hz_linear for a in self._active])
        fading = [a.radio.gains for a in self._active]
        reference = next((g for g in fading if g is not None), None)
        if reference is None:
            gains = np.array([[a.radio.budget.fading.mean] for a in self._active])
            edges = np.array([now, t_change])
            first_block = None
        else:
            coherence_s = reference.coherence_s
            first_block = reference.block_index(now)
            # enough blocks to finish the largest remaining transfer at its mean rate, x2
            mean_rate = split * time_share * share_hz * self._spectral(snr_1hz / share_hz)
            with np.errstate(divide="ignore"):
                need_s = max(a.remaining_bits for a in self._active) / max(mean_rate.min(), 1.0)
            count = int(min(max(2 * need_s / coherence_s + 2, 4), 4096))
            edges = (first_block + 1 + np.arange(count)) * coherence_s
            edges = np.concatenate([[now], edges[edges < t_change]])
            if t_change < math.inf and len(edges) <= count:
                edges = np.append(edges, t_change)
            blocks = len(edges) - 1
            gains = np.array(
                [
                    g.gains(first_block, blocks)
                    if g is not None
                    else np.full(blocks, a.radio.budget.fading.mean)
                    for g, a in zip(fading, self._active, strict=True)
                ]
            )
        rates = (split * time_share * share_hz)[:, None] * self._spectral(
            snr_1hz[:, None] * gains / share_hz
        )
        return edges, rates, first_block

    @staticmethod
    def _delivered_bits(edges: np.ndarray, rates: np.ndarray, until_s: float) -> np.ndarray:
        durations = np.clip(np.minimum(edges[1:], until_s) - edges[:-1], 0.0, None)
        return (rates * durations).sum(axis=1)

    @staticmethod
    def _finish_times(edges: np.ndarray, rates: np.ndarray, remaining: np.ndarray) -> np.ndarray:
        durations = np.diff(edges)
        with np.errstate(invalid="ignore"):
            capacity = rates * durations
            capacity = np.where(np.isfinite(capacity), capacity, np.where(rates > 0, np.inf, 0.0))
        cumulative = np.cumsum(capacity, axis=1)
        out = np.full(len(remaining), math.inf)
        for i, need in enumerate(remaining):
            j = int(np.searchsorted(cumulative[i], need))
            if j < cumulative.shape[1]:
                before = cumulative[i, j - 1] if j > 0 else 0.0
                out[i] = edges[j] + (need - before) / rates[i, j]
        return out

    @staticmethod
    def _count_blocks(
        serving: list[_Active],
        edges: np.ndarray,
        rates: np.ndarray,
        first: int | None,
        until_s: float,
    ) -> None:
        if first is None:
            return
        python = isinstance(edges, list)  # the pure-Python epoch: no array round trip
        if python:
            touched = bisect.bisect_left(edges, until_s)  # blocks begun before until
        else:
            touched = int(np.searchsorted(edges, until_s, side="left"))
        touched = max(1, min(touched, len(rates[0])))
        for item, row in zip(serving, rates, strict=True):
            radio = item.radio
            if radio.gains is None:
                continue
            # blocks up to the radio's last counted one are skipped (they would not count)
            begin = max(0, radio.last_block - first + 1)
            if begin < touched:
                radio.last_block = first + touched - 1
                radio.blocks_served += touched - begin
                zero = row[begin:touched]
                radio.blocks_in_outage += (
                    zero.count(0.0) if python else int(np.count_nonzero(zero == 0.0))
                )

    # -- the fluid server ----------------------------------------------------------------
    def _static_step(self, serving: list[_Active], now: float) -> tuple[list[float], float]:
        """Constant rates (no fading) until the next completion or bandwidth change."""
        bandwidth_hz = self.bandwidth.value_at(now)
        share_hz, time_share, splits = self._shares(serving, bandwidth_hz)
        rates = []
        for item, split in zip(serving, splits, strict=True):
            radio = item.radio
            spectral = math.log1p(radio.snr_1hz_linear * radio.budget.fading.mean / share_hz) / _LN2
            if self.rate_mode == "fixed":
                spectral = self.target_se if spectral >= self.target_se else 0.0
            rates.append(split * time_share * share_hz * spectral)
        end_s = self.bandwidth.next_change_s(now)
        for item, rate in zip(serving, rates, strict=True):
            if rate > 0:
                end_s = min(end_s, now + item.remaining_bits / rate)
        return rates, end_s

    def _bandwidth_at(self, now: float) -> tuple[float, float]:
        """The bandwidth at ``now`` and the time it next changes (inf: never)."""
        if self._constant_hz is not None:  # what value_at and next_change_s give
            return self._constant_hz, math.inf
        return self.bandwidth.value_at(now), self.bandwidth.next_change_s(now)

    def _fading_step(
        self, serving: list[_Active], now: float, max_blocks: int = 24
    ) -> tuple[list[float], list[list[float]], int, float, list[float]] | None:
        """Pure-Python epoch for the common short case: scan blocks until the first transfer
        ends. Returns ``(edges, rates per transfer per block, first block, end, finish
        times)``, or None when ``max_blocks`` reach no event (the vectorised epoch takes
        over).

        The scan runs transfer by transfer, each over the blocks up to the earliest block
        in which a transfer scanned so far ends (``last``); every rate and remaining-bits
        update is the same operation on the same values as a scan block by block.
        """
        bandwidth_hz, t_change = self._bandwidth_at(now)
        share_hz, time_share, splits = self._shares(serving, bandwidth_hz)
        for item in serving:
            if item.radio.gains is not None:
                reference = item.radio.gains
                break
        coherence_s = reference.coherence_s
        first = reference.block_index(now)
        fixed = self.rate_mode == "fixed"
        target_se = self.target_se
        log1p = math.log1p
        stops: list[float] = []  # block ends (the last one cut at the bandwidth change)
        known = 0  # len(stops)
        last = max_blocks - 1  # the last block the scan reaches
        rows: list[list[float]] = []
        ends: list[tuple[int, int, float]] = []  # (transfer, block, time) of those that end
        for i, (item, split) in enumerate(zip(serving, splits, strict=True)):
            radio = item.radio
            gains = radio.gains.gain_list(first, max_blocks) if radio.gains is not None else None
            mean = radio.budget.fading.mean
            # the rate's factor before the spectral efficiency (the same products, in the
            # same order, as _static_step)
            factor = split * time_share * share_hz
            scale = radio.snr_1hz_linear / share_hz
            left = item.remaining_bits
            rates: list[float] = []
            start = now
            j = 0
            while j <= last:
                if j == known:  # the first block end nobody has needed yet
                    stop = (first + j + 1) * coherence_s
                    if t_change < stop:
                        stop = t_change
                    stops.append(stop)
                    known += 1
                    if stop >= t_change:
                        last = j
                else:
                    stop = stops[j]
                spectral = log1p(scale * (gains[j] if gains is not None else mean)) / _LN2
                if fixed:
                    spectral = target_se if spectral >= target_se else 0.0
                rate = factor * spectral
                rates.append(rate)
                carried = rate * (stop - start)  # bits the block can carry
                if rate > 0 and left <= carried:
                    ends.append((i, j, start + left / rate))
                    last = j
                    break
                left -= carried
                start = stop
                j += 1
            rows.append(rates)
        stop = stops[last]
        finish = [math.inf] * len(serving)
        end_s = math.inf
        for i, block, time_s in ends:
            if block == last:
                finish[i] = time_s
                if time_s < end_s:
                    end_s = time_s
        if end_s == math.inf and stop < t_change:
            return None  # max_blocks blocks, and no transfer ends
        edges = [now, *stops[: last + 1]]
        return edges, [rates[: last + 1] for rates in rows], first, min(end_s, stop), finish

    @staticmethod
    def _python_delivered(
        edges: list[float], rates: list[list[float]], until_s: float
    ) -> list[float]:
        out = []
        for row in rates:
            bits = 0.0
            for j, rate in enumerate(row):
                begin = edges[j]
                if begin >= until_s:
                    break
                end = edges[j + 1]
                bits += rate * ((until_s if until_s < end else end) - begin)  # min(end, until)
            out.append(bits)
        return out

    def _epoch_end(self, delay_s: float) -> simpy.Event:
        """One event for the end of the epoch: ``delay_s`` from now, or the next arrival
        (which triggers ``self._wake``) if that comes first."""
        end = self.env.event()
        first = _FirstOf(end)
        self.env.timeout(delay_s).callbacks.append(first)
        self._wake.callbacks.append(first)
        return end

    def _serve(self) -> Generator[simpy.Event, object, None]:
        env = self.env
        while True:
            if not self._active:
                self._wake = env.event()
                yield self._wake
            now = env.now
            self._wake = env.event()
            serving = list(self._active)
            if (
                serving[0].radio.gains is None
                if len(serving) == 1
                else all(item.radio.gains is None for item in serving)
            ):
                rates, end_s = self._static_step(serving, now)
                if not math.isfinite(end_s):
                    raise RuntimeError(f"link {self.name}: no transfer can progress")
                yield self._epoch_end(max(end_s - now, 0.0))
                elapsed = env.now - now
                delivered = [rate * elapsed for rate in rates]
                finish = [
                    now + item.remaining_bits / rate if rate > 0 else math.inf
                    for item, rate in zip(serving, rates, strict=True)
                ]
            elif (quick := self._fading_step(serving, now)) is not None:
                edges_list, rate_rows, first_block, end_s, finish = quick
                yield self._epoch_end(max(end_s - now, 0.0))
                self._count_blocks(serving, edges_list, rate_rows, first_block, env.now)
                delivered = self._python_delivered(edges_list, rate_rows, env.now)
            else:
                edges, matrix, first = self._epoch(now)
                remaining = np.array([a.remaining_bits for a in serving])
                finish_array = self._finish_times(edges, matrix, remaining)
                end_s = min(float(finish_array.min()), float(edges[-1]))
                if not math.isfinite(end_s):
                    raise RuntimeError(f"link {self.name}: no transfer can progress")
                yield self._epoch_end(max(end_s - now, 0.0))
                self._count_blocks(serving, edges, matrix, first, env.now)
                delivered = self._delivered_bits(edges, matrix, env.now).tolist()
                finish = finish_array.tolist()
            reached = env.now
            arrived = self._active[len(serving) :]
            still = []
            for item, t_finish, bits in zip(serving, finish, delivered, strict=True):
                item.remaining_bits -= bits
                due = t_finish <= reached * (1 + 1e-12) + 1e-15
                if due or item.remaining_bits <= item.payload_bits * 1e-12:
                    item.done.succeed()
                else:
                    still.append(item)
            self._active = still + arrived
