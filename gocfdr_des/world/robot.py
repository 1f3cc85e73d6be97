"""Index handles of one mounted arm (UR5e + Robotiq 2F-85) in a compiled scene model."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from gocfdr_des.world.scenes import ARM_JOINTS, GRIPPER_PREFIX

__all__ = ["GRIPPER_CLOSED_CTRL", "GRIPPER_OPEN_CTRL", "HOME_QPOS_RAD", "RobotHandles"]

HOME_QPOS_RAD: tuple[float, ...] = (-1.5708, -1.5708, 1.5708, -1.5708, -1.5708, 0.0)
"""Menagerie UR5e ``home`` keyframe: tool pointing down, in front of the base."""

GRIPPER_OPEN_CTRL = 0.0
"""2F-85 actuator command for fully open fingers (range 0..255)."""

GRIPPER_CLOSED_CTRL = 255.0
"""2F-85 actuator command for fully closed fingers."""


@dataclass(frozen=True)
class RobotHandles:
    """Model indices of robot ``name``; build with :meth:`from_model`.

    Attributes:
        name: Robot name (the mount site was ``mount_<name>``).
        qpos_adr: qpos addresses of the six arm joints.
        dof_adr: dof (qvel) addresses of the six arm joints.
        joint_range_rad: (6, 2) joint limits.
        arm_actuators: actuator ids of the six arm position servos.
        gripper_actuator: actuator id of the finger tendon servo.
        tcp_site: id of the ``pinch`` site between the finger pads (tool centre point).
        hand_body: id of the gripper base body (body1 of the grasp welds).
        body_ids: ids of every body of the arm and gripper.
        left_pad_geoms: collision geoms of the left finger pad.
        right_pad_geoms: collision geoms of the right finger pad.
    """

    name: str
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    joint_range_rad: np.ndarray
    arm_actuators: np.ndarray
    gripper_actuator: int
    tcp_site: int
    hand_body: int
    body_ids: np.ndarray
    left_pad_geoms: np.ndarray
    right_pad_geoms: np.ndarray

    @classmethod
    def from_model(cls, model: mujoco.MjModel, name: str) -> RobotHandles:
        """Look the arm ``name`` up in ``model``.

        Raises:
            ValueError: the model has no arm of that name.
        """
        prefix = f"{name}/"
        try:
            joints = [model.joint(prefix + j) for j in ARM_JOINTS]
        except KeyError as err:
            raise ValueError(
                f"Model has no robot {name!r} (no joint {prefix}{ARM_JOINTS[0]})"
            ) from err
        grip = prefix + GRIPPER_PREFIX
        root = model.body(prefix + "base").id
        bodies = [b for b in range(model.nbody) if _is_descendant(model, b, root)]
        return cls(
            name=name,
            qpos_adr=np.array([j.qposadr[0] for j in joints]),
            dof_adr=np.array([j.dofadr[0] for j in joints]),
            joint_range_rad=np.array([j.range for j in joints]),
            arm_actuators=np.array(
                [model.actuator(prefix + j.removesuffix("_joint")).id for j in ARM_JOINTS]
            ),
            gripper_actuator=model.actuator(grip + "fingers_actuator").id,
            tcp_site=model.site(grip + "pinch").id,
            hand_body=model.body(grip + "base").id,
            body_ids=np.array(bodies),
            left_pad_geoms=np.array([model.geom(grip + f"left_pad{i}").id for i in (1, 2)]),
            right_pad_geoms=np.array([model.geom(grip + f"right_pad{i}").id for i in (1, 2)]),
        )


def _is_descendant(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return False
