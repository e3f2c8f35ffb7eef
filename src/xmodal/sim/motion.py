"""End-effector trajectories: minimum-jerk moves between random poses of the workspace."""

from __future__ import annotations

import numpy as np


def minimum_jerk(tau: np.ndarray) -> np.ndarray:
    """Normalised minimum-jerk position profile on tau in [0, 1]."""
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5


def random_target(rng: np.random.Generator, motion: dict) -> np.ndarray:
    """A pose [x, y, z (m), yaw, pitch, roll (rad)] relative to home.

    Roll and pitch take a random direction with a magnitude in [0.6, 1] x tilt, so every move tilts
    the box enough for the object to slide or roll into a wall.
    """
    trans = rng.uniform(-1, 1, 3) * motion["translation_mm"] * 1e-3
    yaw = rng.uniform(-1, 1) * np.radians(motion["yaw_deg"])
    direction = rng.uniform(0, 2 * np.pi)
    tilt = rng.uniform(0.6, 1.0) * np.radians(motion["tilt_deg"])
    return np.concatenate([trans, [yaw, tilt * np.sin(direction), tilt * np.cos(direction)]])


def random_trajectory(rng: np.random.Generator, n_steps: int, dt: float, motion: dict) -> np.ndarray:
    """Joint targets (n_steps, 6) from home through random minimum-jerk moves with short pauses."""
    path = np.empty((n_steps, 6))
    start, i = np.zeros(6), 0
    while i < n_steps:
        goal = random_target(rng, motion)
        move = max(2, int(rng.uniform(*motion["move_s"]) / dt))
        tau = np.arange(1, move + 1) / move
        segment = start + minimum_jerk(tau)[:, None] * (goal - start)
        pause = int(rng.uniform(*motion["pause_s"]) / dt)
        segment = np.vstack([segment, np.repeat(goal[None], pause, axis=0)])
        take = min(len(segment), n_steps - i)
        path[i : i + take] = segment[:take]
        i += take
        start = goal
    return path
