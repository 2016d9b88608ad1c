"""The robot: the WAM 7-DoF with a wrist F/T sensor and a BarrettHand BH8-282.

``description`` reads and validates ``model_library/robot/wam7_bh8.yaml``; ``links`` turns it into a
tree of links and joints; ``kinematics`` is the servo's pure-numpy model (DH frames, Jacobian,
gravity); ``urdf`` writes the committed URDF; ``pybullet_robot`` loads it into a PyBullet client.
Conventions: SI units, radians, joint order J1..J7, quaternions (x, y, z, w); world frame = the WAM
base frame, origin at the centre of the base mounting plate, x toward the table, z up.

Names are imported on first use, so that the servo's kinematics never loads PyBullet and
``python -m ait.robot.urdf`` runs a module not yet imported.
"""

import importlib

_MODULE_OF = {
    **dict.fromkeys(("DEFAULT_DESCRIPTION_PATH", "RobotDescription", "RobotDescriptionError", "load_description"),
                    "description"),
    **dict.fromkeys(("elbow_position", "flange_pose", "frames_gravity_torques", "grasp_pose", "gravity_torques",
                     "jacobian", "link_frames", "point_jacobian", "potential_energy"), "kinematics"),
    **dict.fromkeys(("ARM_JOINTS", "FINGER_LINKS", "FT_JOINT", "GRASP_LINK", "HAND_JOINTS", "INNER_JOINTS",
                     "OUTER_JOINTS", "PALM_LINK", "SPREAD_JOINTS"), "links"),
    **dict.fromkeys(("DEFAULT_URDF_PATH", "urdf_text", "write_urdf"), "urdf"),
    **dict.fromkeys(("PybulletRobot", "load_robot"), "pybullet_robot"),
}
__all__ = sorted(_MODULE_OF)


def __getattr__(name: str):
    if name not in _MODULE_OF:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_MODULE_OF[name]}"), name)
