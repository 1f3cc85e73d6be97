# factory run: the factory capacity study (make factory; minutes of MuJoCo per point).
# Many robot cells in one co-simulation: each cell its own MuJoCo world (the three tasks in
# turn), its own UE on a 10 m grid around the access point (InF hall, TR 38.901), all
# cells on one uplink, one downlink and one edge GPU pool served with continuous batching.
# Swept: cells x uplink bandwidth x edge GPUs x framework. Not in the paper: its setting is
# one robot cell.
base: cosim_task_level.yaml
name: factory_capacity
description: >-
  Factory capacity: how many robot cells one 5G uplink and one edge GPU server carry, per
  framework, before p95 FDR time passes the deadline (MuJoCo co-simulation, shared radio
  and edge, continuous batching).
fdr:
  serving:
    batching: {mode: continuous}          # vLLM-like; per-request step cost fitted (vLLM)
cosim:
  factory:
    cells: 1
    tasks: [workpiece_sorting, grocery_packing, parcel_palletising]
    spacing: 10 m                         # assumed: cell pitch on the hall floor
    height_difference: 6.5 m              # TR 38.901 InF: h_BS 8 m, h_UT 1.5 m
    deadline: 60 s                        # assumed: a recovery within one task cycle
  render: {episodes: 0}
replications: {count: 2}
report:
  reference: null
  provenance:
    channel: "assumed: one access point, cells on a 10 m grid (InF hall), Table I link otherwise"
    inference: "fitted: roofline calibration (compute/data/measurements.yaml) and continuous batching's per-request step cost (LLM-Inference-Bench, vLLM)"
sweep:
  grid:
    fdr.framework: [goc, textual_constraint, spatial_constraint]
    fdr.serving.gpus: [4, 8]
    channel.uplink.bandwidth: [1 MHz, 5 MHz, 20 MHz]
    cosim.factory.cells: [1, 4, 8, 16]
