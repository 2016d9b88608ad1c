"""The robot: the WAM 7-DoF with a wrist F/T sensor and a BarrettHand BH8-282.

``description`` reads and validates ``model_library/robot/wam7_bh8.yaml``; ``links`` turns it into a
tree of links and joints; ``kinematics`` is the servo's pure-numpy model (DH frames, Jacobian,
gravity); ``urdf`` writes the committed URDF; ``pybullet_robot`` loads it into a PyBullet client.
Conventions: SI units, radians, joint order J1..J7, quaternions (x, y, z, w); world frame = the WAM
base frame, origin at the centre of the base mounting plate, x toward the table, z up.

Import from the module that defines a name (``from ait.robot.kinematics import grasp_pose``): this
package imports none of them, so the servo's kinematics never loads PyBullet.
"""
