"""Perception: a calibrated RGB-D camera, rendered data and the paper's pipeline.

The paper's perception side (Sec. III-B/C) as real computation on MuJoCo-rendered frames:
camera and depth-noise model, dataset generation with ground truth from physics, and the
stage functions (segmentation, back-projection, 3D scene graph, edge points). The shared
data types live in :mod:`gocfdr_des.perception.types`.
"""
