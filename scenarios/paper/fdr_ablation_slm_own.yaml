# The ablation of fdr_ablation_slm.yaml with this project's own components in place of the
# paper's measured inputs (fdr_own_system's: profiled and projected stage costs, measured
# payloads and JPEG, GoC's detection errors from the trained scene graph with acting false
# alarms): CLAIMS.md's own-system column of the ablation claims.
base: fdr_own_system.yaml
name: fdr_ablation_slm_own
description: "GoC with SLM recovery (1B / 11B) against LLM recovery (90B), all tasks. Own-system inputs (fdr_own_system)."
report: {reference: reference/fdr_ablation_paper.yaml}
sweep:
  zip:
    fdr.variant: [slm, llm]
    fdr.goc.task_model: [llama-3.2-1b-instruct, llama-3.2-90b-vision-instruct]
    fdr.goc.motion_model: [llama-3.2-11b-vision-instruct, llama-3.2-90b-vision-instruct]
  grid:
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
    fdr.fault: [object_drop, external_disturbance]
