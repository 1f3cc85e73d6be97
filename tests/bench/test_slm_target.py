"""`gocfdr bench --only slm`'s verdict on the 50 tokens/s decode target, per in-loop engine:
the decode rate excludes the first token (tokenizing and prefill)."""

from __future__ import annotations

from gocfdr_des.bench.slm import CT2_IN_LOOP, LLAMA_CPP, _target_lines
from gocfdr_des.bench.slm_engines import EngineRun
from gocfdr_des.slm.student import Generation


def _run(name: str, tokens: int, wall_s: float, first_s: float) -> EngineRun:
    return EngineRun(name, [Generation("{}", tokens, wall_s)] * 2, [first_s] * 2)


def test_decode_rate_leaves_the_first_token_out_and_each_engine_is_judged() -> None:
    # 50 tokens after the first in 1 s: exactly the target; 40 in 1 s: below it (times
    # exact in binary)
    llama = _run(LLAMA_CPP, 51, 1.5, 0.5)
    ct2 = _run(CT2_IN_LOOP, 41, 1.25, 0.25)
    assert llama.decode_tokens_per_s() == 50.0
    assert llama.tokens_per_s() == 51 / 1.5
    lines = _target_lines([ct2, llama])
    assert lines[0].endswith("decodes 40.0 tokens/s, misses the 50 tokens/s target")
    assert "GOCFDR_SLM_ENGINE=ct2-int8" in lines[0]
    assert lines[1].endswith("decodes 50.0 tokens/s, meets the 50 tokens/s target")


def test_an_engine_not_installed_is_named_with_how_to_install_it() -> None:
    lines = _target_lines([_run(CT2_IN_LOOP, 41, 1.25, 0.25)])
    assert "GOCFDR_SLM_ENGINE=llama-cpp): not measured" in lines[1]
    assert "make setup-llama" in lines[1]
