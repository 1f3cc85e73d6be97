# The ablation of fdr_ablation_sg.yaml with this project's own components in place of the
# paper's measured inputs (fdr_own_system's: profiled and projected stage costs, measured
# payloads and JPEG, GoC's detection errors from the trained scene graph with acting false
# alarms): CLAIMS.md's own-system column of the ablation claims.
base: fdr_own_system.yaml
name: fdr_ablation_sg_own
description: "GoC task-level FDR with the 3D-SG against a 2D-SG. Own-system inputs (fdr_own_system)."
report:
  reference: reference/fdr_ablation_paper.yaml
  provenance:                     # the 2D-SG has no trained network here
    detection: "assumed: the 2D-SG's per-frame detection probability and the baselines'; the 3D-SG's measured from the trained scene graph's held-out counts, its false alarms acting"
sweep:
  zip:
    fdr.variant: [sg3d, sg2d]
    fdr.goc.scene_graph: [3d, 2d]
  grid:
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
    fdr.fault: [object_drop, placement_noise]
