from __future__ import annotations

import pytest

from xmodal.core.channels import CHANNELS
from xmodal.core.errors import InputError
from xmodal.raw.metadata import select_channels

PAIRS = [(c["name"], c["group"]) for c in CHANNELS] + [("gripper_width", "gripper")]


def test_all_keeps_every_channel_in_order():
    assert select_channels(PAIRS, "all", "here") == [name for name, _ in PAIRS]


def test_groups_and_names_select_in_the_datasets_order():
    chosen = select_channels(PAIRS, ["gripper", "mic_2", "pose"], "here")
    assert chosen == ["ee_x", "ee_y", "ee_z", "ee_yaw", "ee_pitch", "ee_roll", "mic_2", "gripper_width"]


def test_an_unknown_name_fails_naming_the_setting_and_what_there_is():
    with pytest.raises(InputError) as err:
        select_channels(PAIRS[:6], ["pose", "tactile"], "config: experiments.x.channels")
    message = str(err.value)
    assert "config: experiments.x.channels" in message and "['tactile']" in message and "groups ['pose']" in message
