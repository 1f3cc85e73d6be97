# The three factory tasks of Sec. V-A as the FDR frameworks see them: the 3D-SG at a fault,
# the objects (for keypoints and edge points in prompts), the motion duration (how often the
# baselines write constraints) and the duration of each fault's recovery motion (t_exe).
# Durations are this tool's assumptions (UR5e-class arm at moderate speed: a pick-and-place
# takes 3-5 s, a waypoint detour 2-3 s); the paper reports none. The paper scenarios take
# t_exe from the co-simulation instead (fdr.recovery_motions: motions/index.csv, the recovery
# motions measured in physics per task, fault type and framework); these distributions hold
# only for a key the index does not list.
workpiece_sorting:
  description: >-
    One robot sorts three workpieces (red, green, blue) into the containers of the same
    colour on the table.
  robots: 1
  motion_duration: 4 s
  triplets:
    - [red workpiece, inside, red container]
    - [green workpiece, standing on, table]
    - [blue workpiece, standing on, table]
    - [robot, next to, green workpiece]
    - [red container, standing on, table]
    - [green container, standing on, table]
    - [blue container, standing on, table]
  objects:
    - {name: red workpiece, position: [0.45, -0.30, 0.82], size: [0.05, 0.05, 0.05]}
    - {name: green workpiece, position: [0.50, 0.00, 0.82], size: [0.05, 0.05, 0.05]}
    - {name: blue workpiece, position: [0.55, 0.25, 0.82], size: [0.05, 0.05, 0.05]}
    - {name: red container, position: [0.20, -0.45, 0.84], size: [0.15, 0.15, 0.08]}
    - {name: green container, position: [0.20, -0.15, 0.84], size: [0.15, 0.15, 0.08]}
    - {name: blue container, position: [0.20, 0.15, 0.84], size: [0.15, 0.15, 0.08]}
    - {name: human, position: [1.10, 0.00, 0.90], size: [0.40, 0.30, 1.75], task_relevant: false}
  recovery_execution:
    object_drop: {dist: lognormal, mean: 4.0 s, std: 0.6 s}
    placement_noise: {dist: lognormal, mean: 3.0 s, std: 0.45 s}
    external_disturbance: {dist: lognormal, mean: 2.5 s, std: 0.4 s}
  recovery_actions: {object_drop: 2, placement_noise: 2, external_disturbance: 2}

grocery_packing:
  description: >-
    Two robots pick a milk carton, a banana and a cup of different shapes and heights from
    the table and place them into the bin, in any order, with a feasible space allocation.
  robots: 2
  motion_duration: 4 s
  triplets:
    - [milk carton, inside, bin]
    - [banana, grasped by, robot 2]
    - [cup, standing on, table]
    - [robot 1, next to, cup]
    - [robot 2, next to, bin]
    - [bin, standing on, table]
  objects:
    - {name: milk carton, position: [0.40, -0.20, 0.88], size: [0.07, 0.07, 0.20]}
    - {name: banana, position: [0.50, 0.05, 0.80], size: [0.18, 0.04, 0.04]}
    - {name: cup, position: [0.45, 0.30, 0.83], size: [0.08, 0.08, 0.10]}
    - {name: bin, position: [0.10, 0.00, 0.86], size: [0.35, 0.30, 0.12]}
    - {name: human, position: [1.10, 0.00, 0.90], size: [0.40, 0.30, 1.75], task_relevant: false}
  recovery_execution:
    object_drop: {dist: lognormal, mean: 4.5 s, std: 0.7 s}
    placement_noise: {dist: lognormal, mean: 3.5 s, std: 0.5 s}
    external_disturbance: {dist: lognormal, mean: 3.0 s, std: 0.45 s}
  recovery_actions: {object_drop: 2, placement_noise: 2, external_disturbance: 2}

parcel_palletising:
  description: >-
    Two robots pick parcels of three sizes from the table and stack them on the pallet in
    the predefined order, larger parcels below smaller ones, stably.
  robots: 2
  motion_duration: 5 s
  triplets:
    - [large parcel, standing on, pallet]
    - [medium parcel, grasped by, robot 1]
    - [small parcel, standing on, table]
    - [robot 2, next to, small parcel]
    - [pallet, next to, table]
  objects:
    - {name: large parcel, position: [0.00, 0.60, 0.25], size: [0.40, 0.30, 0.25]}
    - {name: medium parcel, position: [0.45, -0.10, 0.89], size: [0.30, 0.20, 0.18]}
    - {name: small parcel, position: [0.50, 0.20, 0.86], size: [0.20, 0.15, 0.12]}
    - {name: pallet, position: [0.00, 0.60, 0.07], size: [0.80, 0.60, 0.14]}
    - {name: human, position: [1.10, 0.00, 0.90], size: [0.40, 0.30, 1.75], task_relevant: false}
  recovery_execution:
    object_drop: {dist: lognormal, mean: 5.0 s, std: 0.75 s}
    placement_noise: {dist: lognormal, mean: 4.0 s, std: 0.6 s}
    external_disturbance: {dist: lognormal, mean: 3.0 s, std: 0.45 s}
  recovery_actions: {object_drop: 4, placement_noise: 4, external_disturbance: 2}
