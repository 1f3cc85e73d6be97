"""The co-simulation: episodes of the MuJoCo world (:mod:`gocfdr_des.world`) on the SimPy
clock, under an FDR framework, so that latency has physical consequences.

- :mod:`.episode`: nominal and detection episodes without SimPy; :mod:`.coupled_runner`:
  the world's plan loop on SimPy time, with recoveries inserted;
- :mod:`.bridge` (the SimPy co-simulation of one episode) with :mod:`.episode_config`;
- :mod:`.detection` (task- and motion-level fault detection on scene graphs),
  :mod:`.pipeline_graph` (scene graphs from the perception pipeline);
- recovery: :mod:`.planners` (:mod:`~.planners.context` the interface,
  :mod:`~.planners.symbolic` task level, :mod:`~.planners.waypoint` motion level),
  :mod:`.physics_recovery` (their strategy in physics), :mod:`.twin` and
  :mod:`.contour_twin` (the digital twins that verify waypoints);
- :mod:`.timeline` and :mod:`.media` (keyframes and GIFs).

Importing this package imports :mod:`gocfdr_des.world`, which sets ``MUJOCO_GL=egl``
unless it is already set.
"""

import gocfdr_des.world  # noqa: F401  (sets MUJOCO_GL=egl before mujoco is imported)
