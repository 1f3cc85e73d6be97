"""Differential inverse kinematics for one arm: damped least squares on MuJoCo Jacobians.

The solver keeps its own *commanded* joint vector ``q_cmd`` and evaluates the kinematics on a
private MjData, so commands stay smooth whatever the measured state does (contacts, payload
sag). One :meth:`DifferentialIK.step` per control tick moves ``q_cmd`` toward a top-down tool
pose and writes it to the arm's position servos.

Why not ``mink``: mink 1.3.0 installs and works with MuJoCo 4.0.1, but one ``solve_ik`` (daqp,
one frame task plus configuration limits, on the two-arm scene) measured about 215 us, i.e.
21.5 ms per simulated second at 100 Hz, comparable to the physics itself and too much for the
>= 20x real-time target. The 6x6 damped least-squares step here (about 4x cheaper; joint
limits clipped, joint speed bounded) suffices for the top-down pick-and-place motions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from gocfdr_des.world.robot import RobotHandles

__all__ = ["DifferentialIK", "ToolPose", "top_down_rotation"]


@dataclass(frozen=True)
class ToolPose:
    """A top-down tool pose: TCP position and rotation about world z.

    At ``yaw_rad = 0`` the gripper points straight down and its fingers close along world y;
    positive yaw turns the closing axis counter-clockwise seen from above.
    """

    pos_m: tuple[float, float, float]
    yaw_rad: float = 0.0

    @classmethod
    def at(cls, pos_m: np.ndarray | tuple[float, ...], yaw_rad: float = 0.0) -> ToolPose:
        """Build from any 3-vector."""
        x, y, z = (float(v) for v in pos_m)
        return cls((x, y, z), float(yaw_rad))

    def offset(self, dx_m: float = 0.0, dy_m: float = 0.0, dz_m: float = 0.0) -> ToolPose:
        """The same pose translated in world coordinates."""
        x, y, z = self.pos_m
        return ToolPose((x + dx_m, y + dy_m, z + dz_m), self.yaw_rad)


def top_down_rotation(yaw_rad: float) -> np.ndarray:
    """Rotation matrix of the TCP frame (z along the fingers, pointing down) at ``yaw_rad``.

    Equals ``Rz(yaw) @ diag(1, -1, -1)``.
    """
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])


class DifferentialIK:
    """Damped least-squares IK for the TCP site of one arm.

    Args:
        model: Scene model.
        robot: Handles of the arm.
        q_init_rad: Initial commanded joint vector (usually the measured one).
        damping: Levenberg-Marquardt damping lambda (units of the task error).
        max_joint_speed_rad_s: Bound on the commanded joint speed.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        robot: RobotHandles,
        q_init_rad: np.ndarray,
        damping: float = 0.05,
        max_joint_speed_rad_s: float = 2.0,
    ) -> None:
        if damping <= 0:
            raise ValueError(f"IK damping {damping} must be positive")
        if max_joint_speed_rad_s <= 0:
            raise ValueError(f"Maximum joint speed {max_joint_speed_rad_s} rad/s must be positive")
        self.model = model
        self.robot = robot
        self.damping = float(damping)
        self.max_joint_speed_rad_s = float(max_joint_speed_rad_s)
        self._kin = mujoco.MjData(model)
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self._jac = np.zeros((6, 6))
        self._err = np.zeros(6)
        self._damping_eye = self.damping**2 * np.eye(6)
        self._q_lo = robot.joint_range_rad[:, 0].copy()
        self._q_hi = robot.joint_range_rad[:, 1].copy()
        # per-tick buffers: the arm's qpos/dof addresses as slices when contiguous (views,
        # no fancy-index copy), the target rotation, the quaternion and rotation error
        self._qpos_idx = _as_slice(robot.qpos_adr)
        self._dof_idx = _as_slice(robot.dof_adr)
        self._target_rot = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
        self._quat = np.empty(4)
        self._err_rot = np.empty(3)
        self.q_cmd = np.array(q_init_rad, dtype=float)
        self._forward()

    def reset(self, q_rad: np.ndarray) -> None:
        """Set the commanded joint vector (e.g. to the measured one after a stop)."""
        self.q_cmd = np.array(q_rad, dtype=float)
        self._forward()

    def _forward(self) -> None:
        self._kin.qpos[self._qpos_idx] = self.q_cmd
        mujoco.mj_kinematics(self.model, self._kin)

    def commanded_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """TCP position and rotation matrix at ``q_cmd`` (copies)."""
        site = self.robot.tcp_site
        return self._kin.site_xpos[site].copy(), self._kin.site_xmat[site].reshape(3, 3).copy()

    def pose_error(self, target: ToolPose) -> tuple[np.ndarray, np.ndarray]:
        """World-frame position error (m) and rotation-vector error (rad) at ``q_cmd``."""
        self._pose_error(target)
        return self._err[:3].copy(), self._err[3:].copy()

    def _pose_error(self, target: ToolPose) -> None:
        """:meth:`pose_error` into ``self._err`` (position, then rotation vector)."""
        site = self.robot.tcp_site
        xpos = self._kin.site_xpos[site]
        err = self._err
        x, y, z = target.pos_m
        err[0] = x - xpos[0]
        err[1] = y - xpos[1]
        err[2] = z - xpos[2]
        rot = self._kin.site_xmat[site].reshape(3, 3)
        c, s = math.cos(target.yaw_rad), math.sin(target.yaw_rad)
        target_rot = self._target_rot  # top_down_rotation(target.yaw_rad), in place
        target_rot[0, 0] = c
        target_rot[0, 1] = s
        target_rot[1, 0] = s
        target_rot[1, 1] = -c
        r_err = target_rot @ rot.T
        mujoco.mju_mat2Quat(self._quat, r_err.ravel())
        mujoco.mju_quat2Vel(self._err_rot, self._quat, 1.0)
        err[3:] = self._err_rot

    def step(self, target: ToolPose, dt_s: float) -> float:
        """One DLS update of ``q_cmd`` toward ``target``; returns the position error (m).

        The update is clipped to the joint limits and to ``max_joint_speed_rad_s * dt_s``.
        The arithmetic is that of the plain ``numpy`` expression ``jac.T @ solve(jac @ jac.T +
        lambda^2 I, err)``, written into preallocated buffers (one step per control tick).
        """
        self._pose_error(target)
        mujoco.mj_comPos(self.model, self._kin)
        mujoco.mj_jacSite(self.model, self._kin, self._jacp, self._jacr, self.robot.tcp_site)
        dof = self._dof_idx
        jac = self._jac
        jac[:3] = self._jacp[:, dof]
        jac[3:] = self._jacr[:, dof]
        lhs = jac @ jac.T
        lhs += self._damping_eye
        dq = jac.T @ np.linalg.solve(lhs, self._err)
        max_step = self.max_joint_speed_rad_s * dt_s
        peak = float(np.abs(dq).max())
        if peak > max_step:
            dq *= max_step / peak
        dq += self.q_cmd
        np.maximum(dq, self._q_lo, out=dq)  # np.clip(q_cmd + dq, lo, hi), without its wrapper
        np.minimum(dq, self._q_hi, out=dq)
        self.q_cmd = dq
        self._forward()
        err = self._err
        return math.sqrt(err[0] * err[0] + err[1] * err[1] + err[2] * err[2])


def _as_slice(index: np.ndarray) -> slice | np.ndarray:
    """``index`` as a slice when it is a contiguous ascending run (a view instead of a copy
    when indexing), else unchanged."""
    start = int(index[0])
    if np.array_equal(index, np.arange(start, start + len(index))):
        return slice(start, start + len(index))
    return index
