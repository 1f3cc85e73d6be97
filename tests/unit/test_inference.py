"""The language-model cost model: closed forms, scaling, memory limit, names, calibration."""

from __future__ import annotations

import dataclasses

import pytest

from gocfdr_des.compute.calibration import (
    calibrate,
    calibrate_group,
    calibrated_efficiency,
    family_of,
    samples,
)
from gocfdr_des.compute.cards import (
    hardware_card,
    local_model_card,
    model_card,
    serving_measurements,
)
from gocfdr_des.compute.inference import Efficiency, InferenceCostModel, vision_tokens
from gocfdr_des.compute.tokens import TokenCounter
from gocfdr_des.errors import ScenarioError

A100 = hardware_card("a100-80gb-sxm")
UNIT = Efficiency(1.0, 1.0)


def _model(name: str, tp: int = 1, hw=A100, eff=UNIT, batch: int = 1) -> InferenceCostModel:
    return InferenceCostModel(local_model_card(name), hw, tp=tp, efficiency=eff, batch=batch)


def test_decode_step_is_one_weight_read_plus_kv_at_full_bandwidth() -> None:
    m = _model("llama-3.2-1b-instruct")
    card = m.card
    # closed form: (2 bytes x params + context x KV bytes/token) / bandwidth
    expected = (2 * card.parameters + 1000 * card.kv_bytes_per_token) / (
        A100.memory_bandwidth_bytes_per_s
    )
    assert m.decode_step_s(1000) == pytest.approx(expected, rel=1e-12)
    # GQA KV bytes: 2 x 16 layers x 8 KV heads x 64 x 2 bytes = 32 KiB per token
    assert card.kv_bytes_per_token == 2 * 16 * 8 * 64 * 2


def test_prefill_is_linear_in_tokens_and_parameters_when_compute_bound() -> None:
    m = _model("llama-3.2-11b-vision-instruct")

    # attention adds 2 L P^2 d; without it the FLOP count is exactly 2 N P
    def linear_part(p: int) -> float:
        card = m.card
        return m.prefill_flops(p) - 2 * card.self_attention_layers * p**2 * (
            card.attention_heads * card.head_dim
        )

    assert linear_part(4000) == pytest.approx(2 * linear_part(2000), rel=1e-12)
    assert linear_part(1000) == pytest.approx(2 * m.card.parameters * 1000, rel=1e-12)
    small = _model("llama-3.2-1b-instruct")
    ratio = (m.prefill_flops(2000) - 0) / small.prefill_flops(2000)
    assert ratio == pytest.approx(m.card.parameters / small.card.parameters, rel=0.05)


def test_prefill_is_bounded_below_by_one_weight_read() -> None:
    m = _model("llama-3.2-1b-instruct")
    assert m.prefill_s(1) == pytest.approx(
        m.card.text_weight_bytes / (A100.memory_bandwidth_bytes_per_s), rel=1e-12
    )


def test_total_time_is_ttft_plus_tokens_times_tpot_and_decode_linear_in_output() -> None:
    m = _model("llama-3.2-3b-instruct", eff=Efficiency(0.5, 0.7))
    t = m.timing(500, 200)
    assert t.total_s == pytest.approx(t.ttft_s + 200 * t.tpot_s)
    # decode time over output tokens grows linearly (plus the growing context)
    d1 = m.timing(500, 100).total_s - m.timing(500, 100).ttft_s
    d2 = m.timing(500, 200).total_s - m.timing(500, 200).ttft_s
    assert d2 == pytest.approx(2 * d1, rel=0.01)


def test_tensor_parallel_divides_memory_traffic_and_adds_allreduces() -> None:
    one, four = (
        _model("llama-3.2-11b-vision-instruct"),
        _model("llama-3.2-11b-vision-instruct", tp=4),
    )
    layers = four.card.layers
    comm = (
        2
        * layers
        * (
            A100.interconnect_latency_s
            + 2 * 3 / 4 * four.card.hidden_size * 2 / A100.interconnect_bytes_per_s
        )
    )
    assert four.decode_step_s(100) == pytest.approx(one.decode_step_s(100) / 4 + comm, rel=1e-9)


def test_vision_tokens_of_a_full_hd_frame_use_four_tiles() -> None:
    card = local_model_card("llama-3.2-90b-vision-instruct")
    assert vision_tokens(card, 1920, 1080) == 4 * 1601
    assert vision_tokens(card, 560, 560) == 1601
    with pytest.raises(ScenarioError, match="no vision encoder"):
        vision_tokens(local_model_card("llama-3.2-1b-instruct"), 640, 480)


def test_a_model_that_does_not_fit_is_an_error_with_sizes() -> None:
    small = hardware_card("a100-40gb-sxm")
    with pytest.raises(ScenarioError, match=r"needs .* GB per GPU .* a100-40gb-sxm"):
        _model("llama-3.2-90b-vision-instruct", tp=4, hw=small)
    _model("llama-3.2-90b-vision-instruct", tp=4)  # 4 x 80 GB hold it
    with pytest.raises(ScenarioError, match="context window"):
        _model("llama-3.2-1b-instruct").timing(131_000, 2_000)


def test_unknown_names_get_a_did_you_mean_hint() -> None:
    with pytest.raises(ScenarioError, match=r"did you mean 'llama-3\.2-1b-instruct'"):
        model_card("llama-3.2-1b-instruc")
    with pytest.raises(ScenarioError, match="did you mean 'a100-80gb-sxm'"):
        hardware_card("a100-80gb")


def test_text_calibration_reproduces_its_measurements_within_a_factor() -> None:
    efficiency = calibrate_group("text").efficiency
    assert 0.2 < efficiency.compute < 0.9 and 0.3 < efficiency.bandwidth < 0.9
    assert 0 < calibrated_efficiency().compute < 1
    # every text MBU sample lies within a factor 2.5 of the text median: the shape fits
    text = tuple(e for e in serving_measurements() if family_of(e) == "text")
    for sample in samples(text):
        if sample.quantity == "mbu":
            assert efficiency.bandwidth / 2.5 < sample.value < efficiency.bandwidth * 2.5, sample
    # calibrating on one measurement recovers that measurement's efficiency exactly
    one = {
        "model": "llama-2-7b",
        "parameters": 6.738e9,
        "layers": 32,
        "dtype": "bf16",
        "hardware": "a100-80gb-sxm",
        "gpus": 1,
        "prompt_tokens": 2048,
        "output_tokens": 101,
        "ttft_s": 0.2,
        "tpot_s": 0.012,
    }
    fitted = calibrate((one,))
    card = dataclasses.replace(
        local_model_card("llama-3.2-1b-instruct"),
        name="x",
        parameters=6.738e9,
        layers=32,
        hidden_size=4096,
        attention_heads=32,
        kv_heads=8,
        head_dim=128,
    )
    m = InferenceCostModel(card, A100, tp=1, efficiency=fitted)
    assert m.decode_step_s(2048 + 101 / 2) == pytest.approx(0.012, rel=1e-9)
    assert m.prefill_s(2048) == pytest.approx(0.2, rel=1e-9)


def test_token_counter_estimates_and_counts_exactly_with_a_local_tokenizer(tmp_path) -> None:
    assert TokenCounter(4.0).count("x" * 10) == 3
    from tokenizers import Tokenizer, models, pre_tokenizers

    vocab = {"[UNK]": 0, "red": 1, "workpiece": 2, ",": 3, "(": 4, ")": 5}
    tok = Tokenizer(models.WordLevel(vocab, unk_token="[UNK]"))
    tok.pre_tokenizer = pre_tokenizers.Whitespace()
    tok.save(str(tmp_path / "tokenizer.json"))
    exact = TokenCounter(tokenizer=str(tmp_path))
    assert exact.exact and exact.count("(red workpiece, red)") == 6
    with pytest.raises(ScenarioError, match="no tokenizer file"):
        TokenCounter(tokenizer=str(tmp_path / "missing"))
