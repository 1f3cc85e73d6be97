# Benchmark scenario (reports/BENCHMARKS.md): a 100-point x 1,000-replication fading sweep.
# Table II's link with Rayleigh block fading (10 ms coherence), the fault at a capture,
# all three schemes, bandwidth log-spaced 10 MHz - 1 GHz. No trace is kept.
name: fading_100x1000
description: >-
  Sweep-scale benchmark: 100 bandwidths x 1000 replications x 3 schemes of one fault each
  under Rayleigh block fading.
seed: 100

channel:
  uplink:
    carrier: 3.5 GHz
    distance: 50 m
    tx_power: 24 dBm
    bandwidth: 24 MHz
    path_loss: inf_dl_own
    fading: {m: 1, omega: 1, mode: block, coherence_time: 10 ms}

camera: {width: 1920, height: 1080, fps: 30 Hz}

hardware:
  ue: {profile: ../profiles/rtx2060_goc.yaml}
  edge: {profile: ../profiles/a100x4_goc.yaml}

representations:
  scene_graph:
    example_triplets:
      - [red workpiece, standing on, table]
      - [blue workpiece, grasped by, robot]
      - [robot, next to, table]
  edge_points: {points_per_object: 512, objects: 30, bytes_per_point: 32}
  edge_input: rgbd

simulation: {fault_time: 0 s}
replications: {count: 1000}
report: {trace: false, bootstrap: 100}

sweep:
  grid:
    channel.uplink.bandwidth: {logspace: {start: 10 MHz, stop: 1 GHz, num: 100}}
