# long run: `make reports` copies its committed run, `make long-runs` reruns it
# The statistical abstraction of GoC's perception against the real pipeline in the loop
# (paper Sec. III-B/C): task-level faults, GoC only, each task's episodes run three ways on
# the same replications (the same scene, fault and fault time):
#   - exact graph: the physics scene graph (what cosim_task_level uses);
#   - measured noise: the physics scene graph with the trained scene-graph network's
#     measured per-relation error rates (models/perception/accuracy.json, per fault state),
#     the abstraction a full run can afford;
#   - pipeline: the trained networks on rendered frames of the cell camera (segmentation,
#     back-projection, scene-graph network), at most one run per simulated second.
# False alarms act (cosim.false_alarms: act). The pipeline costs seconds of wall time per
# run on a CPU, so this is a small subset: 6 episodes per point.
base: cosim_task_level.yaml
name: cosim_perception_validation
description: >-
  GoC's task-level episodes with the exact scene graph, with the measured scene-graph noise
  and with the trained perception pipeline in the loop, on the same episodes.
fdr: {framework: goc}
cosim:
  render: {episodes: 0}
replications: {count: 6}
report:
  claims: false                   # a validation subset
sweep:
  grid:
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
  zip:
    cosim.scene_graph.source: [physics, physics, pipeline]
    cosim.perception_noise.from_accuracy: [null, ../../models/perception/accuracy.json, null]
    fdr.variant: [goc exact graph, goc measured noise, goc pipeline]
