# Table II's link with Rayleigh block fading in time instead of the mean SNR: latency
# distributions, tail latency against the 200 ms deadline, and B1/B2 from the crossings of
# the mean and p95 curves (with bootstrap CIs over replications). The fault falls uniformly
# in [1 s, 11 s] and the camera phase is drawn per replication, so the fault meets a random
# point of the frame grid and of the pipeline's busy cycle.
name: fading_sweep
description: >-
  Rayleigh block fading (coherence 5 ms, adaptive rate), random camera phase, a fault
  uniform in 1-11 s, 200 replications per point, log bandwidth sweep 2 MHz - 1 GHz, RGB-D
  edge uplink.
seed: 314159

channel:
  uplink:
    carrier: 3.5 GHz
    distance: 50 m
    tx_power: 24 dBm
    noise_psd: -174 dBm/Hz
    bandwidth: 24 MHz
    path_loss: inf_dl_own
    fading: {model: nakagami, m: 1, omega: 1, mode: block, coherence_time: 5 ms}

camera:
  width: 1920
  height: 1080
  fps: 30 Hz
  random_phase: true

hardware:
  ue: {profile: ../profiles/rtx2060_goc.yaml}
  edge: {profile: ../profiles/a100x4_goc.yaml}

representations:
  scene_graph:
    example_triplets:
      - [red workpiece, standing on, table]
      - [green workpiece, standing on, table]
      - [blue workpiece, grasped by, robot]
      - [robot, next to, table]
      - [red container, standing on, table]
      - [green container, next to, red container]
      - [blue container, next to, green container]
  edge_points: {points_per_object: 512, objects: 30, bytes_per_point: 32}
  edge_input: rgbd

simulation:
  fault_time: 1 s
  fault_spread: 10 s
  frame_policy: skip

replications: {count: 200}
statistics: {deadline: 200 ms}
report: {trace: false, curve_min: 1 MHz, curve_max: 1 GHz}

sweep:
  grid:
    channel.uplink.bandwidth: {logspace: {start: 2 MHz, stop: 1 GHz, num: 19}}
