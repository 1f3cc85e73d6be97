# long run: `make reports` copies its committed run, `make long-runs` reruns it
# The motion-level co-simulation with GoC's own perception (CLAIMS.md's own-system column of
# the motion-level success claims): GoC's checks run on the scene graph with the trained
# scene-graph network's measured per-relation error rates (models/perception/accuracy.json,
# per fault state: its `next to` recall decides when the stop goes), and its false alarms
# act. The waypoint recovery stays the waypoint replanner on the physics state (the recovery
# SLM is trained on task-level commands only), verified in the boxes twin. GoC only: the
# baselines' rows come from cosim_motion_level, on the same episodes.
base: cosim_motion_level.yaml
name: cosim_motion_level_own
description: >-
  MuJoCo co-simulation of motion-level faults with GoC's checks on the measured scene-graph
  errors and acting false alarms.
fdr: {framework: goc}
cosim:
  render: {episodes: 0}
  perception_noise: {from_accuracy: ../../models/perception/accuracy.json}
report:
  claims: own
  provenance:
    perception: "measured: GoC's checks see the scene graph with the trained network's error rates; the waypoint replanner sees the physics state"
    detection: "measured: GoC's checks on the scene graph with the trained network's per-relation error rates (models/perception/accuracy.json), false alarms acting"
    recovery_commands: "assumed: the waypoint replanner on the physics state stands in for the motion-level SLM"
sweep:
  grid:
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
