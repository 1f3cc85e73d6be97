# The ablation of fdr_ablation_dt.yaml with this project's own components in place of the
# paper's measured inputs (fdr_own_system's: profiled and projected stage costs, measured
# payloads and JPEG, GoC's detection errors from the trained scene graph with acting false
# alarms): CLAIMS.md's own-system column of the ablation claims.
base: fdr_own_system.yaml
name: fdr_ablation_dt_own
description: "GoC motion-level recovery with/without edge points and the digital twin. Own-system inputs (fdr_own_system)."
report: {reference: reference/fdr_ablation_paper.yaml}
fdr: {fault: external_disturbance}
sweep:
  zip:
    fdr.variant: [edge_points+twin, edge_points, full_cloud+twin]
    fdr.goc.digital_twin: [true, false, true]
    fdr.goc.edge_points: [true, true, false]
  grid:
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
