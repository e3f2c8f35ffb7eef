"""One object in the box: physics rollouts, sensor synthesis, camera frames and simulator truth."""

from __future__ import annotations

import mujoco
import numpy as np
import pandas as pd
from mujoco import rollout
from scipy.spatial.transform import Rotation

from xmodal.core.channels import CHANNEL_NAMES, TIME_COLUMN
from xmodal.raw.objects import ObjectSpec
from xmodal.sim.motion import random_trajectory
from xmodal.sim.scene import (
    ARM_JOINTS,
    GRASP_JOINTS,
    HIDDEN_GROUP,
    MM,
    BoxGeometry,
    build_scene_xml,
    object_rest_height_m,
    taxel_layout,
)

GRAVITY = np.array([0.0, 0.0, -9.81])


class Twin:
    """Simulates one object in the box. All randomness comes from the generator passed in."""

    def __init__(self, obj: ObjectSpec, sim: dict):
        self.obj, self.sim = obj, sim
        self.model = mujoco.MjModel.from_xml_string(build_scene_xml(obj, sim))
        self.data = mujoco.MjData(self.model)
        self.substeps = round(1.0 / (sim["rate_hz"] * sim["physics_timestep_s"]))
        self.frame_every = round(sim["rate_hz"] / sim["frame_rate_hz"])
        self.box = BoxGeometry(tuple(sim["box"]["outer_mm"]), sim["box"]["wall_mm"])
        pads = sim["pads"]
        self.grasp_centre = np.array([0.0, 0.0, pads["grasp_height_mm"] * MM])
        self.units = taxel_layout({**pads, "box_half_width_mm": self.box.outer_mm[0] / 2})
        self.mics = np.array([[1, 0, 0], [-1, 0, 0]]) * (self.box.outer_mm[0] / 2 + 12) * MM + self.grasp_centre
        m = self.model
        self.arm_qpos = np.array([m.jnt_qposadr[m.joint(j).id] for j in ARM_JOINTS])
        self.grasp_qpos = np.array([m.jnt_qposadr[m.joint(j).id] for j in GRASP_JOINTS])
        self.object_qpos = m.jnt_qposadr[m.joint("object_free").id]
        self.object_dof = m.jnt_dofadr[m.joint("object_free").id]
        self.box_body = m.body("box").id
        self.object_body = m.body("object").id
        self.spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.nstate = mujoco.mj_stateSize(m, self.spec)
        sensor = {
            name: (m.sensor_adr[m.sensor(name).id], m.sensor_dim[m.sensor(name).id])
            for name in ("ft_force", "ft_torque", "object_box")
        }
        self.sensor_slices = {k: slice(a, a + n) for k, (a, n) in sensor.items()}
        self._hand_load()
        self._renderer = None

    # --- state handling -------------------------------------------------------------------------
    def _hand_load(self):
        """Mass and centre of mass of the hand alone (not the box), for taring the wrist F/T."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        mujoco.mj_forward(m, d)
        hand = m.body("hand").id
        self.hand_mass = m.body_mass[hand]
        site = m.site("wrist_ft").id
        # hand frame is aligned with the site frame; the offset is constant
        self.hand_com_from_site = d.xipos[hand] - d.site_xpos[site]

    def _place_object(self, rng: np.random.Generator) -> np.ndarray:
        """Reset, put the object at a random pose on the box floor; return the state vector."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        mujoco.mj_forward(m, d)
        inner = self.box.inner_mm * MM / 2
        margin = self.obj.footprint_radius_mm * MM + 1e-3
        if self.obj.geometry == "box" or self.obj.geometry == "cylinder":
            half = np.array(self.obj.size_mm[:2]) * MM / 2
            yaw = rng.uniform(0, np.pi)
            # exact half-extents of the rotated footprint, so long objects can lie near the walls
            ext = np.abs(np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])) @ (
                half if self.obj.geometry == "box" else np.array([half[0], self.obj.size_mm[1] * MM / 2])
            )
            margin = ext + 1e-3
        else:
            yaw = rng.uniform(0, np.pi)
        xy = rng.uniform(-(inner[:2] - margin), inner[:2] - margin)
        local = np.array([xy[0], xy[1], object_rest_height_m(self.obj) + 5e-4])
        box_pos, box_mat = d.xpos[self.box_body], d.xmat[self.box_body].reshape(3, 3)
        d.qpos[self.object_qpos : self.object_qpos + 3] = box_pos + box_mat @ local
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, (box_mat @ Rotation.from_euler("z", yaw).as_matrix()).ravel())
        d.qpos[self.object_qpos + 3 : self.object_qpos + 7] = quat
        mujoco.mj_forward(m, d)
        state = np.empty(self.nstate)
        mujoco.mj_getState(m, d, state, self.spec)
        return state

    def _rollout(self, state: np.ndarray, targets: np.ndarray):
        states, sensors = rollout.rollout(self.model, self.data, state[None], targets[None])
        return states[0], sensors[0]

    def _qpos(self, states: np.ndarray) -> np.ndarray:
        return states[:, 1 : 1 + self.model.nq]

    def _qvel(self, states: np.ndarray) -> np.ndarray:
        nq, nv = self.model.nq, self.model.nv
        return states[:, 1 + nq : 1 + nq + nv]

    def settle(self, rng: np.random.Generator) -> np.ndarray:
        state = self._place_object(rng)
        n = max(1, round(self.sim["settle_s"] / self.sim["physics_timestep_s"]))
        states, _ = self._rollout(state, np.zeros((n, self.model.nu)))
        return states[-1]

    # --- kinematics ------------------------------------------------------------------------------
    def hand_rotation(self, qpos: np.ndarray) -> Rotation:
        """Hand orientation from the arm joints (yaw about z, then pitch about y, then roll about x)."""
        return Rotation.from_euler("ZYX", qpos[:, self.arm_qpos[3:]])

    def box_frames(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Exact world position (n, 3) and rotation (n, 3, 3) of the box frame, grasp deflection included."""
        m, d = self.model, self.data
        pos, mat = np.empty((len(qpos), 3)), np.empty((len(qpos), 3, 3))
        for i, q in enumerate(qpos):
            d.qpos[:] = q
            mujoco.mj_kinematics(m, d)
            pos[i], mat[i] = d.xpos[self.box_body], d.xmat[self.box_body].reshape(3, 3)
        return pos, mat

    def object_in_box(self, qpos: np.ndarray, box_pos: np.ndarray, box_mat: np.ndarray) -> pd.DataFrame:
        """Simulator truth: the object's centre (mm) and long-edge angle (deg, mod 180) in the box frame."""
        obj_pos = qpos[:, self.object_qpos : self.object_qpos + 3]
        local = np.einsum("nji,nj->ni", box_mat, obj_pos - box_pos) / MM
        obj_rot = Rotation.from_quat(qpos[:, self.object_qpos + 3 : self.object_qpos + 7], scalar_first=True)
        axis = np.einsum("nji,nj->ni", box_mat, obj_rot.apply([1.0, 0.0, 0.0]))
        theta = np.degrees(np.arctan2(axis[:, 1], axis[:, 0])) % 180.0
        if self.obj.is_sphere:
            theta = np.full(len(qpos), np.nan)
        return pd.DataFrame({"x_mm": local[:, 0], "y_mm": local[:, 1], "z_mm": local[:, 2], "theta_deg": theta})

    # --- sensors ---------------------------------------------------------------------------------
    def _tactile(self, grasp: np.ndarray) -> np.ndarray:
        """Unit readings (n, 16) from the box's deflection in the compliant pads."""
        pads = self.sim["pads"]
        r = self.units - self.grasp_centre
        u = grasp[:, None, :3] + np.cross(grasp[:, None, 3:], r[None])  # small-angle displacement
        side = np.sign(r[:, 0])
        normal = pads["grip_force_n"] / (len(r) / 2) + pads["k_normal_n_per_m"] * side * u[..., 0]
        shear = pads["k_shear_n_per_m"] * u[..., 1:]
        sensor_centres = np.repeat(np.array(pads["sensor_y_mm"]) * MM, 4)
        corner = np.stack([r[:, 1] - np.tile(sensor_centres, 2), r[:, 2]], axis=1)
        corner /= np.linalg.norm(corner, axis=1, keepdims=True)
        reading = np.maximum(normal, 0.0) + pads["shear_coupling"] * np.einsum("nuk,uk->nu", shear, corner)
        return np.maximum(reading, 0.0)

    def _wrist(self, sensors: np.ndarray, rot: Rotation) -> np.ndarray:
        """Wrist force/torque (n, 6) in the sensor frame, with the hand's own static load tared."""
        force = sensors[:, self.sensor_slices["ft_force"]]
        torque = sensors[:, self.sensor_slices["ft_torque"]]
        hand_weight = rot.inv().apply(self.hand_mass * GRAVITY)  # gravity on the hand, in the sensor frame
        # the sensor reports the load the child side puts on it: minus the hand's weight at rest
        force = force + hand_weight
        torque = torque + np.cross(self.hand_com_from_site, hand_weight)
        return np.hstack([force, torque])

    def _microphones(
        self, sensors: np.ndarray, qpos: np.ndarray, qvel: np.ndarray, rng: np.random.Generator
    ) -> np.ndarray:
        """Piezo RMS per 20 ms frame (n_frames, 2): impacts and sliding, attenuated with distance."""
        mic = self.sim["mic"]
        contact = sensors[:, self.sensor_slices["object_box"]]
        found, force, where = contact[:, 0] > 0, contact[:, 1:4], contact[:, 4:7]
        magnitude = np.where(found, np.linalg.norm(force, axis=1), 0.0)
        rot = self.hand_rotation(qpos)
        ee = qpos[:, self.arm_qpos[:3]] + np.array(self.sim["arm"]["home_m"])
        local = rot.inv().apply(where - ee) + self.grasp_centre
        dist = np.linalg.norm(local[:, None, :] - self.mics[None], axis=2)
        weighted = magnitude[:, None] * np.exp(-dist / (mic["decay_mm"] * MM))
        impact = np.diff(weighted, axis=0, prepend=weighted[:1])
        obj_vel = qvel[:, self.object_dof : self.object_dof + 3]
        box_vel = np.gradient(ee, self.sim["physics_timestep_s"], axis=0)
        sliding = np.linalg.norm(obj_vel - box_vel, axis=1)
        friction = (magnitude * sliding)[:, None] * np.exp(-dist / (mic["decay_mm"] * MM))
        signal = mic["impact_gain"] * impact + mic["friction_gain"] * friction * rng.standard_normal(friction.shape)
        frames = signal[: len(signal) // self.substeps * self.substeps].reshape(-1, self.substeps, 2)
        return np.sqrt(np.mean(frames**2, axis=1))

    def _noise_sd(self) -> np.ndarray:
        noise = self.sim["noise"]
        return np.array(
            [noise["pose_mm"]] * 3
            + [noise["pose_deg"]] * 3
            + [noise["force_n"]] * 3
            + [noise["torque_nm"]] * 3
            + [noise["tactile_n"]] * 16
            + [noise["mic_v"]] * 2
        )

    def _bias(self, rng: np.random.Generator) -> np.ndarray:
        """Per-recording sensor offsets (none on the joint encoders)."""
        bias = rng.standard_normal(30) * self._noise_sd() * self.sim["noise"]["bias_scale"]
        bias[:6] = 0.0
        return bias

    def _noise(self, clean: np.ndarray, rng: np.random.Generator, bias: np.ndarray) -> np.ndarray:
        sd = self._noise_sd()
        noisy = clean + bias + rng.standard_normal(clean.shape) * sd
        noisy[:, -2:] = np.sqrt(
            clean[:, -2:] ** 2 + (rng.standard_normal((len(clean), 2)) * self.sim["noise"]["mic_v"]) ** 2
        )
        return noisy

    def _channels(
        self, states: np.ndarray, sensors: np.ndarray, rng: np.random.Generator, bias: np.ndarray | None = None
    ):
        """The 30 noisy channels at the sensor rate from physics-rate states; also the sampled qpos
        and the physics-step index of each sample. bias=None draws a new per-recording bias."""
        qpos, qvel = self._qpos(states), self._qvel(states)
        take = np.arange(self.substeps - 1, len(states), self.substeps)  # end of every 20 ms
        q = qpos[take]
        rot = self.hand_rotation(q)
        pose = np.hstack(
            [
                (q[:, self.arm_qpos[:3]] + np.array(self.sim["arm"]["home_m"])) / MM,
                np.degrees(q[:, self.arm_qpos[3:]]),
            ]
        )
        clean = np.hstack(
            [
                pose,
                self._wrist(sensors[take], rot),
                self._tactile(q[:, self.grasp_qpos]),
                self._microphones(sensors, qpos, qvel, rng),
            ]
        )
        return self._noise(clean, rng, self._bias(rng) if bias is None else bias), q, take

    # --- recordings ------------------------------------------------------------------------------
    def record_sequence(self, rng: np.random.Generator, n_steps: int, render: bool = True):
        """Swing the box for n_steps sensor samples. Returns signals, frames [(time, image)], truth.

        render=False skips the camera frames (for benchmarks of the physics alone).
        """
        dt = self.sim["physics_timestep_s"]
        start = self.settle(rng)
        targets = random_trajectory(rng, n_steps * self.substeps, dt, self.sim["motion"])
        states, sensors = self._rollout(start, targets)
        values, q, take = self._channels(states, sensors, rng)
        time = np.arange(n_steps) / self.sim["rate_hz"]
        signals = pd.DataFrame(values, columns=CHANNEL_NAMES)
        signals.insert(0, TIME_COLUMN, time)
        box_pos, box_mat = self.box_frames(q)
        truth = self.object_in_box(q, box_pos, box_mat)
        truth.insert(0, TIME_COLUMN, time)
        frame_steps = np.arange(self.frame_every - 1, n_steps, self.frame_every)
        frames = [(time[i], self.render(states[take[i]])) for i in frame_steps] if render else []
        return signals, frames, truth

    def stream(self, rng: np.random.Generator, n_steps: int, chunk_steps: int = 5):
        """Swing the box and yield (time_s, 30 channels) one sample at a time, simulating only as
        far as needed: the physics runs chunk by chunk (5 samples = 0.1 s by default) from the last
        state. The per-recording bias is drawn once; the microphones' impact term restarts at each
        chunk boundary (one physics step in 50), so a stream is statistically, not bitwise, a recording."""
        dt = self.sim["physics_timestep_s"]
        state = self.settle(rng)
        targets = random_trajectory(rng, n_steps * self.substeps, dt, self.sim["motion"])
        bias = self._bias(rng)
        for first in range(0, n_steps, chunk_steps):
            chunk = targets[first * self.substeps : (first + chunk_steps) * self.substeps]
            states, sensors = self._rollout(state, chunk)
            state = states[-1]
            values, _, _ = self._channels(states, sensors, rng, bias)
            for k, row in enumerate(values):
                yield (first + k) / self.sim["rate_hz"], row

    def snapshot(self, rng: np.random.Generator):
        """Object at a random pose, robot still. Returns the image and its truth row."""
        state = self.settle(rng)
        qpos = state[None, 1 : 1 + self.model.nq]
        box_pos, box_mat = self.box_frames(qpos)
        truth = self.object_in_box(qpos, box_pos, box_mat).iloc[0].to_dict()
        return self.render(state), truth

    def render(self, state: np.ndarray) -> np.ndarray:
        m, d = self.model, self.data
        if self._renderer is None:
            cam = self.sim["camera"]
            self._renderer = mujoco.Renderer(m, cam["height_px"], cam["width_px"])
            self._scene_option = mujoco.MjvOption()
            self._scene_option.geomgroup[HIDDEN_GROUP] = 0
            self._scene_option.sitegroup[:] = 0
        mujoco.mj_setState(m, d, state, self.spec)
        mujoco.mj_forward(m, d)
        self._renderer.update_scene(d, camera="top", scene_option=self._scene_option)
        return self._renderer.render().copy()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
