"""MuJoCo co-simulation of the paper's three factory tasks (Sec. V-A), in the dm_control roles.

- physics, :mod:`.physics`: :mod:`~.physics.scenes` (MJCF + mounted arms),
  :mod:`~.physics.world` (stepping, state checks, snapshots, rendering),
  :mod:`~.physics.robot` (per-arm index handles), :mod:`~.physics.ik` and
  :mod:`~.physics.control` (differential-IK motions as tick-driven state machines),
  :mod:`~.physics.geometry` (AABBs, speeds, tilts);
- task, :mod:`.task`: :mod:`~.task.specs` (task specifications), :mod:`~.task.plans`
  (nominal plans), :mod:`~.task.initial_state` (seeded randomisation), :mod:`~.task.predicates`
  (held, inside, standing on) and :mod:`~.task.success` (success checks);
- the episode loop, :mod:`.runner`: one plan loop (:class:`~.runner.PlanRunner`) on a clock,
  plain (:mod:`.episode`: nominal and detection episodes without SimPy) or on SimPy time
  (:mod:`.coupled_runner`, with recoveries inserted);
- recovery planners, :mod:`.planners`: :mod:`~.planners.context` (the interface),
  :mod:`~.planners.symbolic` (task level), :mod:`~.planners.waypoint` (motion level);
- around them: :mod:`.faults` (seeded fault injection), :mod:`.scene_graph` (3D scene graph
  from the physics state), :mod:`.triplets`, :mod:`.detection` (task- and motion-level fault
  detection), :mod:`.twin` (the digital twin that verifies waypoints), :mod:`.bridge` (the
  SimPy co-simulation of an episode under an FDR framework), :mod:`.timeline` and
  :mod:`.media` (keyframes and GIFs).

Importing this package sets ``MUJOCO_GL=egl`` unless it is already set, so that offscreen
rendering works headless on CPU; import it before anything else imports ``mujoco``.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
