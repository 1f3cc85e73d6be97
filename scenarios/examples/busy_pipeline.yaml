# What the static table hides: a fault that arrives while the pipeline is busy with an
# earlier frame. The fault lands 1 s in, between captures; each scheme detects it with the
# first accepted frame after it, so frame phase, skipped captures and a slow uplink (the
# edge scheme's raw RGB-D frames) add to the latency. Uses the standard's InF-DL path loss
# (with its max() terms), a 5 dB receiver noise figure and an inline UE profile.
name: busy_pipeline
description: >-
  Fault at 1.01 s with a 30 fps camera, latest-frame admission, 3GPP InF-DL path loss and
  a 5 dB noise figure; three bandwidths.
seed: 7

channel:
  uplink:
    carrier: 3.5 GHz
    distance: 20 m
    tx_power: 23 dBm
    noise_psd: -174 dBm/Hz
    noise_figure: 5 dB
    bandwidth: 20 MHz
    path_loss: inf_dl
    fading: {m: 1, omega: 1}

camera:
  width: 1280
  height: 720
  fps: 30 Hz
  rgb_bytes_per_pixel: 3
  depth_bytes_per_pixel: 2

hardware:
  ue:
    name: jetson-class
    description: an embedded UE three times slower than the RTX 2060 profile (illustrative)
    stages:
      segmentation: 92 ms
      back_projection: 12 ms
      sg_extraction: 264 ms
      edge_point_extraction: 802 ms
  edge: {profile: ../profiles/a100x4_goc.yaml}

representations:
  scene_graph:
    example_triplets:
      - [milk carton, standing on, table]
      - [banana, grasped by, left robot]
      - [cup, inside, bin]
      - [right robot, next to, human]
  edge_points: {points_per_object: 512, objects: 12, bytes_per_point: 16}
  edge_input: rgbd

simulation:
  fault_time: 1.01 s
  frame_policy: latest

sweep:
  grid:
    channel.uplink.bandwidth: [5 MHz, 50 MHz, 500 MHz]
