# Ablation of Sec. V-E (Fig. ablation c): 2D-SG (Faster R-CNN on the RGB image, image-plane
# relations) instead of the 3D-SG, task-level faults.
base: fdr_frameworks.yaml         # serving calibration: fdr_frameworks (calibrated, vLLM groups)
name: fdr_ablation_sg
description: GoC task-level FDR with the 3D-SG against a 2D-SG.
report: {reference: reference/fdr_ablation_paper.yaml}
sweep:
  zip:
    fdr.variant: [sg3d, sg2d]
    fdr.goc.scene_graph: [3d, 2d]
  grid:
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
    fdr.fault: [object_drop, placement_noise]
