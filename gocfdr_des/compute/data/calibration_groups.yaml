# calibration_groups.yaml -- the calibration groups of the inference cost model.
#
# A mapping: group name -> group. A group selects the measurements of
# measurements.yaml whose `family` (text / vision: whether the model has an
# image encoder) and `stack` (the serving software) match; an absent key
# matches everything. Each group fits its own efficiencies from its own
# samples (gocfdr_des/compute/calibration.py):
#   bandwidth (MBU)  median of the per-sample decode MBUs (TPOT or reported);
#   compute (MFU) and ttft_overhead  least squares of log TTFT over the group's
#                    prefill samples (the overhead only where the prompts differ).
# A group with fewer than `min_samples` samples of a quantity takes that
# quantity from its `parent` and says so in `gocfdr calibration`; the root has
# no parent and fails with the counts instead.
#
# `fdr.serving.efficiency: calibrated` gives each deployed model the group of
# its family on the scenario's serving stack (`fdr.serving.stack`), i.e. the
# group whose family and stack are exactly those; without a stack, its family
# group. A group name instead applies that group to every model.

all:
  description: every measurement (the single-median calibration of earlier versions)
  min_samples: 2

text:
  description: text-only models (Llama 2 / 3.x decoders), every stack
  family: text
  parent: all
  min_samples: 2

vision:
  description: vision-language models (Llama 3.2 Vision), every stack
  family: vision
  parent: all
  min_samples: 2

tensorrt-llm:
  description: TensorRT-LLM (incl. NVIDIA NIM), every family
  stack: tensorrt-llm
  parent: all
  min_samples: 2

vllm:
  description: vLLM, every family
  stack: vllm
  parent: all
  min_samples: 2

text-tensorrt-llm:
  description: text models on TensorRT-LLM / NIM
  family: text
  stack: tensorrt-llm
  parent: text
  min_samples: 2

text-vllm:
  description: text models on vLLM
  family: text
  stack: vllm
  parent: text
  # one decode sample (the 1B vLLM MBU of the Hazy Research post) is taken on its own:
  # falling back to `text` would give the GoC 1B model TensorRT-LLM-like decoding while the
  # baselines' vision models get vLLM's (a bias in GoC's favour). Prefill has no sample and
  # still comes from `text`.
  min_samples: 1

vision-vllm:
  description: vision models on vLLM
  family: vision
  stack: vllm
  parent: vision
  min_samples: 2

vision-tensorrt-llm:
  description: vision models on TensorRT-LLM (no measurement yet)
  family: vision
  stack: tensorrt-llm
  parent: vision
  min_samples: 2
