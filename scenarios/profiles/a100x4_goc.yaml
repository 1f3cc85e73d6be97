# Edge-side stage costs of the GoC detection pipeline on a server with four NVIDIA A100 GPUs.
name: a100x4
description: edge server with four NVIDIA A100 GPUs (the paper's edge)
source: >-
  goc-fdr-paper.tex, Table II, "Edge Computing" rows. Back-projection is reported there as
  "<1 ms" and the table's end-to-end sums add nothing for it (each edge total equals the
  transmission plus segmentation, 3D-SG and edge-point extraction), so it is 0 ms here; set
  it to e.g. 0.5 ms to bound its effect.
servers: 4
stages:
  segmentation: 3.9 ms
  back_projection: 0 ms
  sg_extraction: 31.62 ms
  edge_point_extraction: 60.3 ms
