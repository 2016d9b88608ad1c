"""Perception: CAMERA_RGBD (and the robot's joint states) to the objects on the table, recognised.

The stages are pure functions (arrays and small dataclasses in and out, no bus): ``cloud`` (the
message's fields to world points), ``plane`` (the table), ``self_filter`` (the robot's own points),
``segment`` (object candidates), ``templates`` (depth templates of the model library, cached on
disk), ``recognition`` (candidates matched to templates: types and coarse poses), ``refine`` (ICP
against the model: pose and fit score, a ``detection.Detection``) and ``pipeline`` (the stages for
one frame, timed); ``tracking`` follows the detections across frames and ``occlusion`` says where a
frame could have shown a tracked object. ``service`` is the ``perception`` service that joins them
on the bus.
"""

import open3d as o3d

# open3d splits RANSAC's draws and ICP's sums over threads and joins them in the order the threads
# finish: the same frame gave slightly different planes and poses from run to run, and lockstep runs
# with vision diverged within seconds. On one thread every frame's result is the same each time.
o3d.utility.set_max_threads(1)
