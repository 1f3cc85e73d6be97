# Online adaptive offloading under a random walk of the available uplink bandwidth: for
# motion-level faults Algorithm 1 picks local_motion below B1 and edge above it, every
# decision window, from a bandwidth estimated (EWMA) from the UE's own transfers and a
# small status probe; the oracle decides from the true bandwidth. Faults arrive as a
# Poisson process; every 0.5 s the bandwidth takes a log-normal step (2 dB std) within
# 5 MHz - 500 MHz, starting at 30 MHz, just above B1.
name: online_walk
description: >-
  Online Algorithm 1 for motion-level faults, bandwidth a geometric random walk (0.5 s
  steps, 2 dB) in 5-500 MHz from 30 MHz, 1 s windows, EWMA 0.3, Poisson faults at 0.5 Hz.
seed: 4242

channel:
  uplink:
    carrier: 3.5 GHz
    distance: 50 m
    tx_power: 24 dBm
    bandwidth: 30 MHz
    path_loss: inf_dl_own
    fading: {m: 1, omega: 1, mode: block, coherence_time: 5 ms}
    bandwidth_profile:
      random_walk: {step: 0.5 s, sigma_db: 2, low: 5 MHz, high: 500 MHz}

camera: {width: 1920, height: 1080, fps: 30 Hz, random_phase: true}

hardware:
  ue: {profile: ../profiles/rtx2060_goc.yaml}
  edge: {profile: ../profiles/a100x4_goc.yaml}

representations:
  scene_graph:
    example_triplets:
      - [parcel, grasped by, left robot]
      - [left robot, next to, human]
      - [small parcel, standing on, large parcel]
  edge_points: {points_per_object: 512, objects: 30, bytes_per_point: 32}
  edge_input: rgbd

simulation: {frame_policy: skip, horizon: 60 s}

cell:
  faults: {process: poisson, rate: 0.5 Hz, motion_fraction: 1.0}
  duration: 60 s

online: {fault_level: motion, window: 1 s, ewma_alpha: 0.3, probe_bytes: 1500}

replications: {count: 10}
report: {trace: false}
