# UE-side stage costs of the GoC detection pipeline on one NVIDIA GeForce RTX 2060.
name: rtx2060
description: RGB-D camera host with one NVIDIA GeForce RTX 2060 (the paper's UE)
source: >-
  goc-fdr-paper.tex, Table II ("End-to-End Fault Detection Latency Breakdown", local rows):
  profiled costs of YOLO11n-seg segmentation, depth back-projection, TripletGCN 3D-SG
  extraction and attention-based edge-point extraction.
servers: 1
stages:
  segmentation: 30.81 ms
  back_projection: 4 ms
  sg_extraction: 87.93 ms
  edge_point_extraction: 267.42 ms
