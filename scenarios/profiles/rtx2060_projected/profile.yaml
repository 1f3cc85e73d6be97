# Projected with gocfdr profile --from ../cpu_measured --card rtx-2060 --dtype fp32
# --efficiency kernel-class:
# a roofline projection of the counted FLOPs / bytes of 6 frames at 1920x1080 measured on
# cpu-epyc-zen5-kvm-2vcpu (cpu), not a measurement.
# Each stage's kind of kernel fixes the roof its measured time calibrates: a torch stage
# (convolutions, matrix products) is compute bound, e_compute = (FLOPs / peak) / (measured
# time - operators x overhead); a NumPy stage is memory bound, e_memory = (bytes read and
# written / bandwidth) / (measured time - operators x overhead); the other roof is taken
# at 100 %. Each stage keeps its own efficiency on the target (none is borrowed from
# another stage), so a torch stage scales with the peak ratio and a NumPy stage with the
# bandwidth ratio, and pays the target card's per-operator overhead for every operator it
# dispatched on the measured device. A first-order estimate, not a measurement.
# Validated error (network stages, projected / published YOLO11n-seg times): ratios 0.0374
# to 1.0474, a factor of 26.74 either way.
name: rtx2060-projected
description: rtx-2060 (fp32), projected by roofline from the measured cpu_measured
source: roofline projection onto rtx-2060 (fp32) of ../cpu_measured
servers: 1
stages:
  segmentation:
    dist: empirical
    file: stage_samples/segmentation.csv
  back_projection:
    dist: empirical
    file: stage_samples/back_projection.csv
  sg_extraction:
    dist: empirical
    file: stage_samples/sg_extraction.csv
  edge_point_extraction:
    dist: empirical
    file: stage_samples/edge_point_extraction.csv
