# long run: `make reports` copies its committed run, `make long-runs` reruns it
# GoC's digital twin from edge-point contours against the exact boxes (paper Sec. III-C,
# IV-B "Edge points", IV-D): the motion-level recoveries of cosim_motion_level, GoC only,
# each task's episodes run twice on the same replications (the same scene, fault and fault
# time), once verified on the exact collision boxes (what the shipped co-simulation uses),
# once on the contour prisms built from a rendered depth frame of the cell camera with its
# noise model (cosim/contour_twin.py). In contours mode every verification is also made on
# the boxes, so the report counts where the two twins disagree. 10 episodes per point.
base: cosim_motion_level.yaml
name: cosim_twin_contours
description: >-
  GoC's motion-level recoveries verified on a digital twin of contour prisms from rendered
  depth, beside the exact-box twin on the same episodes.
fdr: {framework: goc}
cosim:
  render: {episodes: 0}
replications: {count: 10}
report:
  claims: false                   # a validation subset; cosim_motion_level carries the claims
sweep:
  grid:
    fdr.task: [workpiece_sorting, grocery_packing, parcel_palletising]
  zip:
    cosim.twin.geometry: [boxes, contours]
    fdr.variant: [goc + box twin, goc + contour twin]
