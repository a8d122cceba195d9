"""The 15-D command layout: one definition, the helpers that build and read it."""

import numpy as np
import pytest

from strider_plan.commands.layout import CHANNELS, COMMAND_DIM, FEET, FOOT, POSTURE, VEL, channel_index, make_command, read_command


def test_slices_cover_the_channels_once() -> None:
    idx = np.concatenate([np.arange(COMMAND_DIM)[s] for s in (VEL, POSTURE, FOOT["left"], FOOT["right"])])
    assert list(idx) == list(range(COMMAND_DIM)) == list(range(len(CHANNELS)))
    assert list(np.arange(COMMAND_DIM)[FEET]) == list(range(7, 15))
    assert [CHANNELS[i] for i in channel_index(["h", "right_yaw"])] == ["h", "right_yaw"]


def test_make_and_read_round_trip() -> None:
    c = make_command(vel=[0.1, 0.0, 0.2], posture=[0.7, 0.0, 0.1, 0.0], feet={"right": [0.2, -0.2, 0.0, 0.1]})
    parts = read_command(c)
    assert parts.vel.tolist() == [0.1, 0.0, 0.2] and parts.posture[0] == 0.7
    assert not parts.left.any() and parts.right.tolist() == [0.2, -0.2, 0.0, 0.1]


def test_bad_input_names_what_was_expected() -> None:
    with pytest.raises(KeyError, match="unknown command channels"):
        channel_index(["speed"])
    with pytest.raises(KeyError, match="unknown foot"):
        make_command(feet={"middle": [0, 0, 0, 0]})
    with pytest.raises(ValueError, match=r"shape \(15,\)"):
        read_command(np.zeros(14))
