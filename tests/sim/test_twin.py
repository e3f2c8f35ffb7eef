"""The simulated twin: rates, channels, determinism, stability, and sensors that respond to the object."""

import numpy as np
import pytest

from xmodal.core.channels import CHANNEL_NAMES, TIME_COLUMN
from xmodal.core.seeding import generator
from xmodal.sim.motion import minimum_jerk, random_trajectory
from xmodal.sim.twin import Twin


@pytest.fixture(scope="module")
def heavy_prism(config, objects):
    twin = Twin(objects.get("prism_heavy"), config["simulation"])
    signals, frames, truth = twin.record_sequence(generator(3, "test"), 500)
    twin.close()
    return twin, signals, frames, truth


def test_minimum_jerk_profile_is_smooth():
    tau = np.linspace(0, 1, 101)
    s = minimum_jerk(tau)
    assert s[0] == 0 and s[-1] == pytest.approx(1)
    assert np.all(np.diff(s) >= 0)
    assert np.gradient(s, tau)[[0, -1]] == pytest.approx([0, 0], abs=1e-3)


def test_trajectory_tilts_within_the_workspace(config):
    motion = config["simulation"]["motion"]
    path = random_trajectory(generator(0, "t"), 10_000, 0.002, motion)
    tilt = np.degrees(np.abs(path[:, 4:]))
    assert tilt.max() <= motion["tilt_deg"] + 1e-9
    assert tilt.max() > 0.6 * motion["tilt_deg"]
    assert np.abs(path[:, :3]).max() <= motion["translation_mm"] * 1e-3 + 1e-12


def test_recording_has_30_channels_at_50_hz_and_10_hz_frames(heavy_prism):
    _, signals, frames, truth = heavy_prism
    assert list(signals.columns) == [TIME_COLUMN, *CHANNEL_NAMES] and len(CHANNEL_NAMES) == 30
    assert np.allclose(np.diff(signals[TIME_COLUMN]), 0.02)
    assert len(frames) == 100 and np.allclose(np.diff([t for t, _ in frames]), 0.1)
    assert frames[0][1].shape == (96, 96, 3)
    assert len(truth) == len(signals)


def test_same_seed_same_recording(config, objects):
    twin = Twin(objects.get("sphere_small"), config["simulation"])
    a = twin.record_sequence(generator(7, "det"), 100)
    b = twin.record_sequence(generator(7, "det"), 100)
    c = twin.record_sequence(generator(8, "det"), 100)
    twin.close()
    assert a[0].equals(b[0]) and a[2].equals(b[2])
    assert all(np.array_equal(fa[1], fb[1]) for fa, fb in zip(a[1], b[1]))
    assert not a[0].equals(c[0])


def test_object_stays_inside_the_walls_and_moves(heavy_prism):
    twin, _, _, truth = heavy_prism
    half = twin.box.inner_mm / 2
    assert (np.abs(truth["x_mm"]) < half[0]).all() and (np.abs(truth["y_mm"]) < half[1]).all()
    assert truth["z_mm"].between(0, twin.obj.height_mm).all()  # never through the floor
    travel = np.hypot(np.diff(truth["x_mm"]), np.diff(truth["y_mm"])).sum()
    assert travel > 100  # it slides around, it is not glued to the floor


def test_tactile_pads_feel_where_the_object_is(config, objects):
    """The object's weight twists the box about the finger axis; the pads' shear pattern shows it.

    The torsion feature (upper minus lower units, front sensors minus back ones) must follow the
    object's y position even after the end-effector pose is regressed out, so it is information
    from the object, not from the tilt alone.
    """
    twin = Twin(objects.get("prism_heavy"), config["simulation"])
    offsets = twin.units - twin.grasp_centre
    front = np.sign(np.tile(np.repeat(config["simulation"]["pads"]["sensor_y_mm"], 4), 2))
    weights = front * np.sign(offsets[:, 2])
    torsion, y, pose = [], [], []
    for seed in range(3):
        signals, _, truth = twin.record_sequence(generator(seed, "tactile"), 400)
        torsion.append(signals.filter(like="tactile").to_numpy() @ weights)
        y.append(truth["y_mm"].to_numpy())
        pose.append(np.radians(signals[["ee_yaw", "ee_pitch", "ee_roll"]].to_numpy()))
    twin.close()
    torsion, y, pose = np.concatenate(torsion), np.concatenate(y), np.concatenate(pose)
    design = np.c_[np.sin(pose), np.cos(pose), np.ones(len(pose))]
    residual = torsion - design @ np.linalg.lstsq(design, torsion, rcond=None)[0]
    assert abs(np.corrcoef(torsion, y)[0, 1]) > 0.8
    assert abs(np.corrcoef(residual, y)[0, 1]) > 0.4


def test_microphones_hear_wall_impacts(heavy_prism, config):
    _, signals, _, _ = heavy_prism
    mic = signals[["mic_1", "mic_2"]].to_numpy()
    floor = config["simulation"]["noise"]["mic_v"]
    assert (mic >= 0).all()
    assert np.percentile(mic, 99) > 5 * floor  # impacts stand well above the noise floor


def test_wrist_load_is_tared_for_the_hand(heavy_prism, config, objects):
    _, signals, _, _ = heavy_prism
    # box + object weight remain: the hand's own 0.6 kg does not
    expected = 9.81 * (config["simulation"]["box"]["mass_kg"] + objects.get("prism_heavy").mass_g / 1000)
    force = np.linalg.norm(signals[["ft_fx", "ft_fy", "ft_fz"]].to_numpy(), axis=1)
    assert np.median(force) == pytest.approx(expected, rel=0.15)
