"""Measure the geometry stages on rendered frames: contour error against the true outlines
and the time of back-projection (figures for the model card and BENCHMARKS.md).

``python -m gocfdr_des.perception.geometry_eval [--seeds N] [--resolution WxH]`` renders the
initial state of each task for seeds ``0 .. N-1`` with the cell's ``rgbd`` camera (noisy
depth, stream ``("perception", "geometry_eval", seed)``), back-projects each object with the
true masks, selects its edge points by geometric saliency, fits its contour and compares it
with :func:`gocfdr_des.perception.ground_truth.body_outline`. It prints one row per object
and the median back-projection time (wall clock: a measurement, not a result), and the
measured bytes of each representation of every frame
(:func:`~gocfdr_des.perception.representations.frame_representation_bytes`: the exact
scene graph's triplet text, 32-byte points, contours of the edge points, raw RGB-D).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gocfdr_des.perception.backproject import back_project
from gocfdr_des.perception.cli import parse_resolution
from gocfdr_des.perception.contour import (
    DEFAULT_OUTLINE_POINTS,
    contour_error_m,
    fit_contour_spline,
)
from gocfdr_des.perception.edge_points import select_edge_points
from gocfdr_des.perception.representations import frame_representation_bytes
from gocfdr_des.perception.types import InstanceMasks
from gocfdr_des.rng import stream
from gocfdr_des.world.scenes import HUMAN_BODY, SCENE_NAMES

__all__ = ["ObjectContourError", "evaluate", "main"]


@dataclass(frozen=True)
class ObjectContourError:
    task: str
    seed: int
    label: str
    points: int
    mean_m: float
    max_m: float


def evaluate(
    seeds: Sequence[int], width_px: int = 640, height_px: int = 480, voxel_m: float = 0.005
) -> tuple[list[ObjectContourError], list[float], list[dict[str, object]]]:
    """Contour errors of every visible object, the back-projection times (s) and the
    representation bytes of every frame."""
    from gocfdr_des.perception.camera import RgbdCamera
    from gocfdr_des.perception.ground_truth import body_outline
    from gocfdr_des.scenario.perception_schema import RgbdCameraConfig
    from gocfdr_des.world.scene_graph import SceneGraphBuilder
    from gocfdr_des.world.task.initial_state import make_world

    config = RgbdCameraConfig(width=width_px, height=height_px)
    errors: list[ObjectContourError] = []
    times_s: list[float] = []
    payloads: list[dict[str, object]] = []
    for task in SCENE_NAMES:
        for seed in seeds:
            world = make_world(task, seed)
            nodes = (*world.layout.objects, HUMAN_BODY)
            camera = RgbdCamera(world, config, nodes)
            frame, _ = camera.capture(stream(seed, "perception", "geometry_eval", task))
            camera.close()
            masks = InstanceMasks.of_renderer(frame.instance_ids, frame.nodes)
            start = time.perf_counter()
            clouds = back_project(
                frame.depth_m, frame.intrinsics, masks, frame.cam_to_world, voxel_m, frame.rgb
            )
            times_s.append(time.perf_counter() - start)
            objects = [c for c in clouds if c.label != HUMAN_BODY and len(c.points_m) >= 3]
            edges = [select_edge_points(c) for c in objects]
            splines = [fit_contour_spline(e) for e in edges]
            graph = SceneGraphBuilder(world).compute()
            sizes = frame_representation_bytes(
                frame, clouds, edges, splines, [tuple(t) for t in graph.triplets]
            )
            payloads.append({"task": task, "seed": seed, **sizes.as_dict()})
            for cloud, spline in zip(objects, splines, strict=True):
                contour = spline.contour(DEFAULT_OUTLINE_POINTS)  # fit_contour, fitted once
                outline, _, _ = body_outline(world, world.body_id(cloud.label))
                error = contour_error_m(contour, outline)
                errors.append(
                    ObjectContourError(
                        task, seed, cloud.label, len(cloud.points_m), error["mean"], error["max"]
                    )
                )
    return errors, times_s, payloads


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--resolution", default="640x480", help="WxH")
    args = parser.parse_args(argv)
    width, height = parse_resolution(args.resolution)
    errors, times_s, payloads = evaluate(range(args.seeds), width, height)
    print("task,seed,object,points,contour_error_mean_mm,contour_error_max_mm")
    for e in errors:
        print(f"{e.task},{e.seed},{e.label},{e.points},{e.mean_m * 1e3:.2f},{e.max_m * 1e3:.2f}")
    means = np.array([e.mean_m for e in errors])
    maxima = np.array([e.max_m for e in errors])
    print(
        f"# {len(errors)} objects: mean error median {np.median(means) * 1e3:.2f} mm "
        f"(mean {means.mean() * 1e3:.2f} mm), max error median {np.median(maxima) * 1e3:.2f} mm"
        f" (largest {maxima.max() * 1e3:.2f} mm)"
    )
    print("task,seed," + ",".join(f"{k}_bytes" for k in list(payloads[0])[2:]))
    for p in payloads:
        print(",".join(str(v) for v in p.values()))
    print(
        f"# back-projection at {width}x{height}: median {np.median(times_s) * 1e3:.1f} ms "
        f"over {len(times_s)} frames"
    )


if __name__ == "__main__":
    main()
