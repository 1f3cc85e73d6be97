# Sensitivity of Table II and the thresholds B1/B2 (table2_rgbd, Sec. IV-C / V-F) to the
# representation sizes and the profiled stage costs. The outputs are the closed forms of
# Sec. IV-C (the DES equals them in the static setting of table2_rgbd), so no simulation
# and no noise; ranges: +-20 % around the paper's profiled costs (run-to-run and device
# variation, a judgement) and the edge-point layout and count the paper leaves open.
base: table2_rgbd.yaml
name: sensitivity_table2_rgbd
description: >-
  Tornado and Morris sensitivity of the Table II latencies and B1/B2 to the edge-point
  payload and the UE / edge stage costs.

sensitivity:
  replications: 1
  method: morris
  morris: {trajectories: 10, levels: 4}
  outputs: reference
  inputs:
    representations.edge_points.points_per_object:
      {low: 256, high: 1024, integer: true, distribution: log_uniform, note: "paper: 512"}
    representations.edge_points.objects: {low: 15, high: 45, integer: true, note: "not stated; 30 fits Table II"}
    representations.edge_points.bytes_per_point: {low: 16, high: 32, integer: true, note: "xyz+rgb packed to PCL padded"}
    hardware.ue.stages.segmentation: {low: 24.6 ms, high: 37.0 ms, note: "30.81 ms +-20 %"}
    hardware.ue.stages.back_projection: {low: 2 ms, high: 6 ms, note: "4 ms"}
    hardware.ue.stages.sg_extraction: {low: 70.3 ms, high: 105.5 ms, note: "87.93 ms +-20 %"}
    hardware.ue.stages.edge_point_extraction: {low: 213.9 ms, high: 320.9 ms, note: "267.42 ms +-20 %"}
    hardware.edge.stages.segmentation: {low: 3.1 ms, high: 4.7 ms, note: "3.9 ms +-20 %"}
    hardware.edge.stages.back_projection: {low: 0 ms, high: 1 ms, note: "printed as <1 ms"}
    hardware.edge.stages.sg_extraction: {low: 25.3 ms, high: 37.9 ms, note: "31.62 ms +-20 %"}
    hardware.edge.stages.edge_point_extraction: {low: 48.2 ms, high: 72.4 ms, note: "60.3 ms +-20 %"}
