"""One frame through the stages, each timed by the caller's clock (the service passes
``ctx.perf_counter``, a bench ``time.perf_counter``), so that the figures come from the same place
as the rest of the rig's.

What stands on the table is thinned to one point per voxel of about the point spacing at 320x240
before the robot filter and DBSCAN, whose costs would otherwise grow fourfold at 640x480.

Each candidate is then matched against the templates ("recognise") and the match refined by ICP
("refine"); a candidate that no template or no model fits is kept apart as unknown, not forced to a
type. The table found in one frame is handed to the next (``known_table``) and kept while the
frames still show it as it was (``plane.table_in``): RANSAC runs when the table is first seen, or
moved, or hidden. Without ``templates`` the library's own are used, from the disk cache (built there on first
use); a service passes ``load_templates()`` from its start-up, to keep that I/O out of its loop.
"""

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import open3d as o3d

from ait.runtime.params import param
from services.perception.cloud import DepthFrame, points_from_depth
from services.perception.detection import Detection
from services.perception.plane import PlaneParams, Table, standing_on, table_in
from services.perception.recognition import RecognitionParams, recognise, table2world_from_plane
from services.perception.refine import RefineParams, best_detection
from services.perception.segment import Candidate, SegmentParams, candidates
from services.perception.self_filter import RobotFilter
from services.perception.templates import Templates, load_templates

STAGES = ("cloud", "plane", "self_filter", "segment", "recognise", "refine")


@dataclass(frozen=True)
class PipelineParams:
    voxel_m: float = param(0.005, "the cloud segmented and matched: one point per voxel of this size")
    plane: PlaneParams = param(PlaneParams(), "the table")
    segment: SegmentParams = param(SegmentParams(), "object candidates standing on it")
    recognition: RecognitionParams = param(RecognitionParams(), "candidates matched to templates")
    refine: RefineParams = param(RefineParams(), "ICP against the model: pose and fit")


@dataclass(frozen=True, eq=False)
class FrameResult:
    table: Table  # for the next frame of the same camera (``known_table``)
    table_kept: bool  # the known table kept, not found afresh
    candidates: list[Candidate]  # everything standing on the table, largest first
    detections: list[Detection]  # the candidates recognised, in the candidates' order
    unknown: list[Candidate]  # the candidates that no known type fits
    stage_s: dict[str, float]  # seconds per stage, in the order of STAGES


def perceive(frame: DepthFrame, joint_rad: Mapping[str, float], robot: RobotFilter, clock: Callable[[], float],
             params: PipelineParams = PipelineParams(), templates: Templates | None = None,
             known_table: Table | None = None) -> FrameResult:
    """The table, the object candidates and the objects recognised among them in one frame, with
    the robot at ``joint_rad``; raises ``BadFrame`` (from the stages) for a frame that cannot be used.
    ``known_table``: the table of an earlier frame of the same camera (intrinsics and pose), kept if
    this frame still shows it."""
    templates = templates or load_templates()
    times = [clock()]
    points_m, _ = points_from_depth(frame.depth_m, frame.intrinsics, frame.camera2world)
    times.append(clock())
    table, kept = table_in(points_m, params.plane, known_table)
    on_table = _thinned(points_m[standing_on(table.plane, points_m, params.plane)], params.voxel_m)
    times.append(clock())
    objects_m = on_table[~robot.robot_points(on_table, joint_rad)]
    times.append(clock())
    found = candidates(objects_m, table.plane, params.segment)
    times.append(clock())
    table2world = table2world_from_plane(table.plane)
    matches = [recognise(candidate, table2world, templates, params.recognition) for candidate in found]
    times.append(clock())
    detections = [best_detection(candidate, proposed, templates, table2world, params.refine)
                  for candidate, proposed in zip(found, matches)]
    times.append(clock())
    return FrameResult(table, kept, found, [d for d in detections if d],
                       [c for c, d in zip(found, detections) if not d],
                       {stage: end - start for stage, start, end in zip(STAGES, times, times[1:])})


def _thinned(points_m: np.ndarray, voxel_m: float) -> np.ndarray:
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points_m))
    return np.asarray(cloud.voxel_down_sample(voxel_m).points)
