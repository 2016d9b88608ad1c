"""Recognition's acceptance test: ARAT objects at random places and yaws on the table, in the rig
camera's noisy frames, against the truth the scene was made from (only here, never in perception).

Run with ``-s`` to see the error distribution, overall and per type.
"""

import math
import time

import numpy as np
from scipy.spatial.transform import Rotation

from ait.model_library import bounding_box, load_object, rest_height
from services.camera.mirror import ObjectPose
from services.perception.pipeline import perceive
from tests.services.perception.conftest import TABLE, joint_angles

ARAT = ("cube_25mm", "cube_50mm", "cube_75mm", "cube_100mm", "ball_75mm")
SCENES = 50
WORKSPACE_M = ((0.3, -0.7), (0.75, 0.05))  # in the camera's view, clear of the arm in its neutral pose
GAP_M = 0.03  # between the objects' bounding circles: DBSCAN (1.5 cm) tells them apart
MATCH_M = 0.05  # a detection this near an object is of it
PERCENTILES = (50, 90, 95, 99, 100)


def random_scene(rng: np.random.Generator) -> list[ObjectPose]:
    """One to three ARAT objects standing at random places and yaws, apart by ``GAP_M`` at least."""
    placed: list[tuple[str, np.ndarray, float]] = []
    count = rng.integers(1, 4)
    while len(placed) < count:
        type_name = str(rng.choice(ARAT))
        xy, reach = rng.uniform(*WORKSPACE_M), _reach_m(type_name)
        if all(np.linalg.norm(xy - other) >= reach + _reach_m(other_type) + GAP_M for other_type, other, _ in placed):
            placed.append((type_name, xy, reach))
    return [ObjectPose(f"{type_name}_{i}", type_name, (*xy, rest_height(load_object(type_name))),
                       tuple(Rotation.from_euler("z", rng.uniform(0, 2 * math.pi)).as_quat()))
            for i, (type_name, xy, _) in enumerate(placed)]


def _reach_m(type_name: str) -> float:
    """Radius of the object's footprint's bounding circle, whatever its yaw."""
    return float(np.linalg.norm(bounding_box(load_object(type_name))[1][:2]))


def yaw_error_rad(found_xyzw, truth_xyzw, period_rad: float) -> float:
    """The yaws' difference, modulo the symmetry's period (0 for an object that any yaw fits)."""
    if period_rad == 0:
        return 0.0
    difference = (_yaw_rad(found_xyzw) - _yaw_rad(truth_xyzw)) % period_rad
    return min(difference, period_rad - difference)


def _yaw_rad(xyzw) -> float:
    rotation = Rotation.from_quat(xyzw).as_matrix()
    return math.atan2(rotation[1, 0], rotation[0, 0])


def compared(truth: list[ObjectPose], detections) -> tuple[list[tuple], int]:
    """(type, type found or None, position error m, yaw error rad) per object, and the detections
    of no object."""
    left = list(detections)
    rows = []
    for obj in truth:
        distances = [np.linalg.norm(d.position_m[:2] - obj.position_m[:2]) for d in left]
        if not distances or min(distances) > MATCH_M:
            rows.append((obj.type, None, math.nan, math.nan))
            continue
        found = left.pop(int(np.argmin(distances)))
        period = load_object(obj.type).symmetry.yaw_period_rad
        rows.append((obj.type, found.type, float(np.linalg.norm(found.position_m - obj.position_m)),
                     yaw_error_rad(found.orientation_xyzw, obj.orientation, period)))
    return rows, len(left)


def report(rows: list[tuple]) -> None:
    print(f"\n{len(rows)} objects; position error mm / yaw error deg at percentiles {PERCENTILES}")
    for name in (None, *ARAT):
        mine = [row for row in rows if name in (None, row[0]) and row[1] is not None]
        if not mine:
            continue
        position_mm = np.percentile([1e3 * row[2] for row in mine], PERCENTILES)
        yaw_deg = np.percentile([math.degrees(row[3]) for row in mine], PERCENTILES)
        right = sum(row[0] == row[1] for row in rows if name in (None, row[0]))
        total = sum(name in (None, row[0]) for row in rows)
        print(f"  {name or 'all':<11} type {right:3d}/{total:<3d} position {np.round(position_mm, 1)} "
              f"yaw {np.round(yaw_deg, 1)}")
    for row in rows:
        if row[0] != row[1]:
            print(f"  {row[0]} taken for {row[1]}")


def test_arat_objects_at_random_places_and_yaws_are_recognised(camera, robot_filter):
    rng = np.random.default_rng(2024)
    rows, extra = [], 0
    for _ in range(SCENES):
        truth = random_scene(rng)
        result = perceive(camera.frame([TABLE, *truth]), joint_angles(), robot_filter, time.perf_counter)
        scene_rows, scene_extra = compared(truth, result.detections)
        rows += scene_rows
        extra += scene_extra
    report(rows)
    found = [row for row in rows if row[0] == row[1]]
    assert len(found) >= 0.98 * len(rows)
    assert extra == 0, "a detection where there is no object"
    assert np.median([row[2] for row in found]) <= 0.01
    assert np.median([row[3] for row in found]) <= math.radians(5)
