# A factory cell: eight RGB-D cameras watching their robots, placed uniformly in a 60 m x
# 40 m hall around one edge access point, share a 100 MHz uplink (OFDMA equal share) and a
# four-GPU edge server whose queue serves motion-level faults first. Each UE has its own
# Poisson fault process (one fault per 10 s, 30 % motion-level), Rayleigh block fading and
# log-normal shadowing with the standard's sigma_SF (InF-DL, 7.2 dB). With the edge scheme
# every camera streams raw RGB-D frames, so the shared band and the edge queue saturate;
# the local schemes uplink only when they detect a fault.
name: factory_cell
description: >-
  8 UEs in a 60 x 40 m hall, OFDMA uplink of 20/100/400 MHz, 4 edge GPUs with priority for
  motion-level faults, Poisson faults 0.1 Hz per UE (30 % motion), Rayleigh block fading,
  shadowing, 20 replications of 60 s.
seed: 8

channel:
  uplink:
    carrier: 3.5 GHz
    distance: 30 m            # unused: placements are drawn in the hall
    tx_power: 23 dBm
    noise_figure: 5 dB
    bandwidth: 100 MHz
    path_loss: inf_dl
    fading: {m: 1, omega: 1, mode: block, coherence_time: 5 ms}
    shadowing: true
    access: ofdma

camera: {width: 1920, height: 1080, fps: 30 Hz, random_phase: true}

hardware:
  ue: {profile: ../profiles/rtx2060_goc.yaml}
  edge: {profile: ../profiles/a100x4_goc.yaml}

representations:
  scene_graph:
    example_triplets:
      - [milk carton, standing on, table]
      - [banana, grasped by, left robot]
      - [cup, inside, bin]
      - [right robot, next to, human]
  edge_points: {points_per_object: 512, objects: 30, bytes_per_point: 32}
  edge_input: rgbd

simulation: {frame_policy: skip, horizon: 60 s}

cell:
  ues: 8
  placement: {hall: [60 m, 40 m], height_difference: 4 m}
  faults: {process: poisson, rate: 0.1 Hz, motion_fraction: 0.3}
  edge_queue: priority
  duration: 60 s

replications: {count: 20}
report: {trace: false}

sweep:
  grid:
    channel.uplink.bandwidth: [20 MHz, 100 MHz, 400 MHz]
