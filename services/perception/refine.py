"""A recognised candidate's pose refined by ICP against its type's model, and the fit scored.

Point-to-plane ICP (open3d) of the candidate's points onto surface samples of the model, from the
template's coarse pose. The points only cover the sides that face the camera, so they are the
source: each finds its nearest model point, while hidden model surfaces stay unmatched. ICP moves in
all six degrees of freedom; the result is then put back in the resting pose (upright on the table,
``rest_height`` above it), keeping its place on the table and its yaw, since the objects stand.
The fit score is the fraction of the candidate's points within ``inlier_m`` of the model so posed;
of several types proposed by recognition the best fit wins, the template's score breaking a tie.

Each type's model is made into an open3d cloud once and kept, with a scipy KD-tree of it for the
fit, which is open3d's ``evaluate_registration`` fitness without the tree open3d would build afresh
on every call (most of that call's time). ICP itself stays open3d's: its iterations cost less than
a scipy query each, which would make up for the tree it builds.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np
import open3d as o3d
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from ait.runtime.params import param
from services.perception.detection import Detection
from services.perception.recognition import Match
from services.perception.segment import Candidate
from services.perception.templates import Templates

REGISTRATION = o3d.pipelines.registration


@dataclass(frozen=True)
class RefineParams:
    max_correspondence_m: float = param(0.015, "ICP's pairs: the coarse pose is within a cell and half a yaw step")
    iterations: int = param(20, "ICP iterations at the most")
    converged_rmse_m: float = param(1e-5, "ICP stops once an iteration moves the pairs' RMS distance by less than this "
                                          "and their share by less than converged_fitness (open3d's default, 1 um, "
                                          "took twice the iterations to move the pose by 0.2 mm at most)")
    converged_fitness: float = param(1e-3, "and the share of the points paired by less than this (a point in 1000)")
    inlier_m: float = param(0.006, "a point this close to the model is on it (6 mm quantisation at 1.5 m)")
    min_fit: float = param(0.85, "a fit below this is unknown (the right type fits 0.93 and better, a wrong "
                                 "one of the same height 0.8 at most)")


def best_detection(candidate: Candidate, matches: list[Match], templates: Templates, table2world: np.ndarray,
                   params: RefineParams = RefineParams()) -> Detection | None:
    """The detection of the best-fitting of the proposed types, or None when none fits ``min_fit``."""
    fitted = [(detection, match) for match in matches
              if (detection := refine(candidate, match, templates, table2world, params))]
    if not fitted:
        return None
    return max(fitted, key=lambda pair: (pair[0].score, pair[1].score))[0]


def refine(candidate: Candidate, match: Match, templates: Templates, table2world: np.ndarray,
           params: RefineParams = RefineParams()) -> Detection | None:
    """The candidate's detection at the refined pose, or None when the fit is below ``min_fit``."""
    t = match.type_index
    period, rest_m = templates.yaw_period_rad[t], templates.rest_height_m[t]
    model, tree = _model(templates, t)
    seen = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(candidate.points_m))
    coarse = resting_pose(table2world, match.xy_m, match.yaw_rad, rest_m)
    world2model = REGISTRATION.registration_icp(
        seen, model, params.max_correspondence_m, np.linalg.inv(coarse),
        REGISTRATION.TransformationEstimationPointToPlane(),
        REGISTRATION.ICPConvergenceCriteria(params.converged_fitness, params.converged_rmse_m,
                                            params.iterations)).transformation
    on_table = np.linalg.inv(table2world) @ np.linalg.inv(world2model)
    yaw = math.atan2(on_table[1, 0], on_table[0, 0]) % period if period else 0.0
    pose = resting_pose(table2world, on_table[:2, 3], yaw, rest_m)
    fit = fitness(candidate.points_m, tree, params.inlier_m, np.linalg.inv(pose))
    if fit < params.min_fit:
        return None
    return Detection(templates.types[t], pose[:3, 3], Rotation.from_matrix(pose[:3, :3]).as_quat(), fit)


def fitness(source_m: np.ndarray, tree: cKDTree, inlier_m: float, transformation: np.ndarray) -> float:
    """The share of ``source_m`` that ``transformation`` puts within ``inlier_m`` of a target point
    (open3d's ``evaluate_registration(...).fitness``)."""
    distance, _ = tree.query(_moved(source_m, transformation), distance_upper_bound=inlier_m)
    return float(np.isfinite(distance).mean()) if len(distance) else 0.0


def _moved(points_m: np.ndarray, transformation: np.ndarray) -> np.ndarray:
    return points_m @ transformation[:3, :3].T + transformation[:3, 3]


@functools.lru_cache(maxsize=64)
def _model(templates: Templates, type_index: int) -> tuple[o3d.geometry.PointCloud, cKDTree]:
    """One type's model points (object frame) with their normals as an open3d cloud, and their
    KD-tree; made once per type."""
    points, normals = templates.model(type_index)
    model = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    model.normals = o3d.utility.Vector3dVector(normals)
    return model, cKDTree(points)


def resting_pose(table2world: np.ndarray, xy_m: np.ndarray, yaw_rad: float, rest_height_m: float) -> np.ndarray:
    """object2world (4, 4) of an object standing upright on the table at ``xy_m`` (table frame),
    turned by ``yaw_rad`` about the table's normal."""
    on_table = np.eye(4)
    on_table[:3, :3] = Rotation.from_euler("z", yaw_rad).as_matrix()
    on_table[:3, 3] = (*xy_m, rest_height_m)
    return table2world @ on_table
