# GoC's FDR time with its per-check detection and false-alarm probabilities taken from the
# scene-graph network's measured relation counts (models/perception/accuracy.json,
# test split of the 1500-frame rendered dataset) instead of the assumed
# fdr.goc.detection_probability of fdr_frameworks. The check of each fault type watches one
# relation (object_drop: grasped by; placement_noise: the task's place relation;
# external_disturbance: next to); see `gocfdr perception detection --accuracy FILE`.
# Everything else is fdr_frameworks'.
base: fdr_frameworks.yaml
name: fdr_measured_detection
description: >-
  GoC fault detection and recovery with detection errors measured on rendered frames by the
  committed perception networks (segmentation + TripletGCN scene graph), three tasks x three
  fault types.
fdr:
  detection:
    from_accuracy: ../../models/perception/accuracy.json
report:
  reference: reference/fdr_paper.yaml
  claims: false                   # the paper's claims stay with fdr_frameworks (assumed rates)
sweep:
  grid:
    fdr.framework: [goc]
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
    fdr.fault: [object_drop, placement_noise, external_disturbance]
