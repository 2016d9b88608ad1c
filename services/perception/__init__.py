"""Perception: CAMERA_RGBD (and the robot's joint states) to the objects on the table, recognised.

The stages as pure functions (arrays and small dataclasses in and out, no bus): ``cloud`` (the
message's fields to world points), ``plane`` (the table), ``self_filter`` (the robot's own points),
``segment`` (object candidates), ``templates`` (depth templates of the model library, cached on
disk), ``recognition`` (candidates matched to templates: type and coarse pose), ``refine`` (ICP
against the model: pose and fit score, ``detection.Detection``) and ``pipeline`` (the stages for
one frame, timed).
"""
