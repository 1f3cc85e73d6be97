# Ablation of Sec. V-D (Fig. ablation a): the fine-tuned SLMs (1B task-level, 11B
# motion-level) against the LLM (Llama-3.2-90B) in the GoC framework, same detection.
base: fdr_frameworks.yaml         # serving calibration: fdr_frameworks (calibrated, vLLM groups)
name: fdr_ablation_slm
description: GoC with SLM recovery (1B / 11B) against LLM recovery (90B), all tasks.
report: {reference: reference/fdr_ablation_paper.yaml}
sweep:
  zip:
    fdr.variant: [slm, llm]
    fdr.goc.task_model: [llama-3.2-1b-instruct, llama-3.2-90b-vision-instruct]
    fdr.goc.motion_model: [llama-3.2-11b-vision-instruct, llama-3.2-90b-vision-instruct]
  grid:
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
    fdr.fault: [object_drop, external_disturbance]
