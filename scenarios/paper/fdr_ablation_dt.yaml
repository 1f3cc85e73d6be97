# Ablation of Sec. V-D (Fig. ablation b): edge-point extraction and digital-twin
# verification for motion-level faults. Without the twin one SLM proposal is executed
# unverified and succeeds with the round success probability; a failure is detected again.
# Without edge points the full point cloud (960 x 540 points x 12 B) is uplinked.
base: fdr_frameworks.yaml         # serving calibration: fdr_frameworks (calibrated, vLLM groups)
name: fdr_ablation_dt
description: GoC motion-level recovery with/without edge points and the digital twin.
fdr: {fault: external_disturbance}
report: {reference: reference/fdr_ablation_paper.yaml}
sweep:
  zip:
    fdr.variant: [edge_points+twin, edge_points, full_cloud+twin]
    fdr.goc.digital_twin: [true, false, true]
    fdr.goc.edge_points: [true, true, false]
  grid:
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
