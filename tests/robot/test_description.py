"""The description loads, and a bad file is refused with the file, the field and the reason."""

import re

import numpy as np
import pytest
import yaml

from ait.robot.description import DEFAULT_DESCRIPTION_PATH, RobotDescriptionError, load_description
from ait.robot.inertia import combined
from ait.robot.links import PALM_LINK, carried_inertial, robot_links


def test_the_committed_description_loads_with_the_reference_numbers(desc):
    assert desc.arm.dh.shape == (7, 3)
    assert desc.arm.j1_height_m == 0.346
    np.testing.assert_array_equal(desc.arm.home_rad, [0, -1.9, 0, 3.14, 0, 0, 0])
    assert [body.mass_kg for body in desc.arm.links] == [10.768, 3.875, 1.802, 2.173, 0.357, 0.409, 0.075]
    assert desc.hand.inner.upper_rad == 2.443 and desc.hand.outer.upper_rad == 0.838


def test_the_hand_weighs_about_1_2_kg(desc):
    links = robot_links(desc)
    palm = next(link for link in links if link.name == PALM_LINK)
    hand = combined([palm.inertial, carried_inertial(links, PALM_LINK)])
    assert hand.mass_kg == pytest.approx(1.2, abs=0.01)


_REMOVED = object()


def _edit(path: str, value=_REMOVED):
    """An edit of the parsed file: sets the dotted ``path`` (list indices as numbers) or removes it."""
    def edit(data):
        *parents, last = (int(key) if key.isdigit() else key for key in path.split("."))
        for key in parents:
            data = data[key]
        if value is _REMOVED:
            del data[last]
        else:
            data[last] = value
    return edit


BAD_EDITS = {
    "missing field": (_edit("arm.motor_torque_limits_n_m"), "arm.motor_torque_limits_n_m", "missing"),
    "unknown field": (_edit("hand.palm.colour", "grey"), "hand.palm.colour", "unknown field"),
    "wrong shape": (_edit("arm.dh", [[0.0, 0.0, 0.0]] * 6), "arm.dh", "shape (7, 3)"),
    "not a number": (_edit("ft_sensor.mass_kg", "heavy"), "ft_sensor.mass_kg", "expected numbers"),
    "not finite": (_edit("arm.velocity_limits_rad_s", [0.75, float("nan"), 2, 2, 2.5, 2.5, 2.5]),
                   "arm.velocity_limits_rad_s", "not finite"),
    "negative mass": (_edit("arm.links.2.mass_kg", -1.8), "arm.links[2].mass_kg", "must be positive"),
    "limits reversed": (_edit("arm.position_limits_rad.3", [3.1, -0.9]), "arm.position_limits_rad[3]",
                        "lower limit not below upper"),
    "home out of range": (_edit("arm.home_rad.1", -2.5), "arm.home_rad[1]", "outside position_limits_rad"),
    "hand limits reversed": (_edit("hand.inner.upper_rad", -1.0), "hand.inner", "lower_rad not below upper_rad"),
    "spreading thumb": (_edit("hand.fingers.2.spread_sign", 1), "hand.fingers", "F3 does not"),
    "bad axis": (_edit("base.shapes.0.axis", "w"), "base.shapes[0].axis", "expected x, y or z"),
    "seven links expected": (_edit("arm.links", [{"mass_kg": 1.0, "shapes": []}]), "arm.links", "7 entries"),
}


@pytest.mark.parametrize("edit, field, reason", BAD_EDITS.values(), ids=BAD_EDITS.keys())
def test_a_bad_file_is_refused_naming_file_field_and_reason(tmp_path, edit, field, reason):
    data = yaml.safe_load(DEFAULT_DESCRIPTION_PATH.read_text())
    edit(data)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(RobotDescriptionError, match=re.escape(f"{path}: {field}: ") + ".*" + re.escape(reason)):
        load_description(path)


def test_an_unreadable_file_is_refused_naming_it(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text("arm: [unclosed")
    with pytest.raises(RobotDescriptionError, match=re.escape(f"{path}: cannot read")):
        load_description(path)
