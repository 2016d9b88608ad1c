"""Perception: CAMERA_RGBD (and the robot's joint states) to object candidates on the table.

So far the stages as pure functions (arrays and small dataclasses in and out, no bus): ``cloud``
(the message's fields to world points), ``plane`` (the table), ``self_filter`` (the robot's own
points), ``segment`` (object candidates) and ``pipeline`` (the stages for one frame, timed).
"""
