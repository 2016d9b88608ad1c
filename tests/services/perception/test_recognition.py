"""Recognition and refinement on points worked out by hand: the table frame, the resting pose, a
cube found at its pose from the sides a camera sees, and a shape no type fits left unknown."""

import math

import numpy as np
import open3d as o3d
import pytest
from scipy import ndimage
from scipy.spatial.transform import Rotation

from ait.model_library import Box, load_object
from services.perception.plane import Plane
from services.perception.recognition import RecognitionParams, recognise, table2world_from_plane
from services.perception.refine import _model, best_detection, fitness, refine, resting_pose
from services.perception.segment import Candidate, candidates
from services.perception.templates import load_templates, primitive_surface, surface_points

FLAT = Plane(np.array([0.0, 0.0, 1.0]), 0.0)
TOWARD_CAMERA = np.array([-0.6, 0.0, 0.8])  # the rig's camera looks down at about 55 deg from behind


def test_the_table_frame_measures_heights_along_the_normal():
    tilt = math.radians(5)
    table = Plane(np.array([math.sin(tilt), 0.0, math.cos(tilt)]), -0.1)
    table2world = table2world_from_plane(table)
    points = np.random.default_rng(0).uniform(-1, 1, (20, 3))
    local = (points - table2world[:3, 3]) @ table2world[:3, :3]
    assert local[:, 2] == pytest.approx(table.heights_m(points))
    assert table2world[:3, :3].T @ table2world[:3, :3] == pytest.approx(np.eye(3))
    assert np.linalg.det(table2world[:3, :3]) == pytest.approx(1.0)
    assert table2world[1, 0] == 0.0, "x: the world's x laid on the table"
    assert table2world_from_plane(Plane(np.array([0.0, 0.0, 1.0]), -0.1))[:3, 3] == pytest.approx([0, 0, 0.1])


def test_the_resting_pose_stands_the_object_on_the_table_turned_about_its_normal():
    table2world = table2world_from_plane(Plane(np.array([0.0, 0.0, 1.0]), -0.1))
    pose = resting_pose(table2world, np.array([0.5, -0.2]), math.radians(30), 0.025)
    assert pose[:3, 3] == pytest.approx([0.5, -0.2, 0.125])
    assert pose[:3, :3] == pytest.approx(Rotation.from_euler("z", 30, degrees=True).as_matrix())


def seen_points(shape_points: np.ndarray, normals: np.ndarray, rest_height_m: float, xy_m, yaw_deg: float,
                rng: np.random.Generator) -> np.ndarray:
    """What a camera toward ``TOWARD_CAMERA`` sees of a surface standing on the flat table, with
    3 mm of noise, above the plane stage's 12 mm margin."""
    turn = Rotation.from_euler("z", yaw_deg, degrees=True)
    points = turn.apply(shape_points) + (*xy_m, rest_height_m)
    facing = turn.apply(normals) @ TOWARD_CAMERA > 0.1
    points = points[facing] + rng.normal(scale=0.003, size=(facing.sum(), 3))
    return points[points[:, 2] > 0.012]


@pytest.fixture(scope="module")
def templates():
    return load_templates()


def test_a_cube_seen_from_the_camera_is_found_at_its_pose(templates):
    model = load_object("cube_50mm")
    points = seen_points(*surface_points(model, 0.005), 0.025, (0.5, -0.2), 20.0, np.random.default_rng(1))
    [candidate] = candidates(points, FLAT)
    table2world = table2world_from_plane(FLAT)
    match = recognise(candidate, table2world, templates)[0]
    assert templates.types[match.type_index] == "cube_50mm"
    assert math.degrees(match.yaw_rad) == pytest.approx(20, abs=5)
    assert match.xy_m == pytest.approx([0.5, -0.2], abs=0.005)
    found = refine(candidate, match, templates, table2world)
    assert found.type == "cube_50mm"
    assert found.position_m == pytest.approx([0.5, -0.2, 0.025], abs=0.002)
    assert Rotation.from_quat(found.orientation_xyzw).as_euler("xyz", degrees=True) == pytest.approx([0, 0, 20], abs=1)
    assert found.score > 0.95


def test_a_shape_no_type_has_is_unknown(templates):
    slab = Box(position_m=(0.0, 0.0, 0.0), orientation=(0.0, 0.0, 0.0, 1.0), size_m=(0.04, 0.12, 0.05))
    points = seen_points(*primitive_surface(slab, 0.005), 0.025, (0.5, -0.2), 0.0, np.random.default_rng(2))
    [candidate] = candidates(points, FLAT)
    table2world = table2world_from_plane(FLAT)
    proposed = recognise(candidate, table2world, templates)
    assert best_detection(candidate, proposed, templates, table2world) is None, "as high as a 5 cm cube, but long"


def scores_shift_by_shift(candidate, table2world, templates, params=RecognitionParams()):
    """Each template's best score and shift, trying the shifts one after the other: what
    ``recognise`` works out for every shift at once."""
    near = np.flatnonzero(np.abs(templates.top_m - candidate.height_m) <= params.height_window_m)
    points_m = candidate.points_m[::math.ceil(len(candidate.points_m) / params.max_points)]
    local = (points_m - table2world[:3, 3]) @ table2world[:3, :3]
    centre = ((candidate.centre_m - table2world[:3, 3]) @ table2world[:3, :3])[:2]
    size, s, tol = templates.grid_cells, params.search_cells, params.tolerance_m
    cells = np.round((local[:, :2] - centre) / templates.cell_m).astype(int) + size // 2
    seen = np.zeros((size + 2 * s, size + 2 * s), bool)
    on_grid = np.all((cells >= -s) & (cells < size + s), axis=1)
    seen[tuple((cells[on_grid] + s).T)] = True
    seen = ndimage.binary_dilation(seen, np.ones((3, 3), bool))
    interior = templates.upper_lo_m[near] > params.visible_above_m
    best, shift = np.full(near.size, -1.0), np.zeros((near.size, 2))
    for a in range(-s, s + 1):
        for b in range(-s, s + 1):
            i, j = cells[:, 0] - a, cells[:, 1] - b
            valid = (i >= 0) & (i < size) & (j >= 0) & (j < size)
            i, j, h = i[valid], j[valid], local[valid, 2]
            upper_lo, upper_hi = templates.upper_lo_m[near] - tol, templates.upper_hi_m[near] + tol
            lower_lo, lower_hi = templates.lower_lo_m[near] - tol, templates.lower_hi_m[near] + tol
            on_surface = ((upper_lo[:, i, j] <= h) & (h <= upper_hi[:, i, j])
                          | (lower_lo[:, i, j] <= h) & (h <= lower_hi[:, i, j]))
            covered = (interior & seen[s + a:s + a + size, s + b:s + b + size]).sum(axis=(1, 2))
            scores = on_surface.sum(axis=1) / len(local) * covered / interior.sum(axis=(1, 2))
            better = scores > best
            best[better], shift[better] = scores[better], (a, b)
    return near, best, centre + shift * templates.cell_m


def test_every_shift_at_once_scores_as_shift_by_shift(templates):
    rng = np.random.default_rng(4)
    table2world = table2world_from_plane(FLAT)
    for type_name, height_m in [("cube_50mm", 0.025), ("cube_75mm", 0.0375), ("ball_75mm", 0.0375)]:
        model = load_object(type_name)
        points = seen_points(*surface_points(model, 0.005), height_m, (0.5, -0.2), rng.uniform(0, 90), rng)
        [candidate] = candidates(points, FLAT)
        for offset in rng.normal(0.0, 0.006, (4, 3)):  # the centre off by up to a few cells, the top by mm
            moved = Candidate(candidate.points_m + offset, candidate.box_min_m, candidate.box_max_m,
                              candidate.height_m + offset[2])
            near, best, xy = scores_shift_by_shift(moved, table2world, templates)
            matches = recognise(moved, table2world, templates, RecognitionParams(hypotheses=len(templates.types)))
            assert matches, type_name
            for match in matches:
                [k] = [k for k in range(near.size) if templates.type_index[near[k]] == match.type_index
                       and best[k] == match.score and templates.yaw_rad[near[k]] == match.yaw_rad]
                assert match.xy_m == pytest.approx(xy[k], abs=1e-12)
                of_type = templates.type_index[near] == match.type_index
                assert match.score == best[of_type].max()


def test_the_fit_is_open3d_evaluate_registration_fitness_on_a_tree_kept_per_type(templates):
    rng = np.random.default_rng(6)
    t = templates.types.index("cube_75mm")
    model, tree = _model(templates, t)
    assert _model(templates, t)[1] is tree, "built once per type"
    points, _ = templates.model(t)
    seen = points[rng.integers(len(points), size=400)] + rng.normal(0.0, 0.004, (400, 3)) + (0.5, -0.2, 0.04)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(seen))
    for _ in range(5):
        world2model = np.eye(4)
        world2model[:3, :3] = Rotation.from_rotvec(rng.normal(0.0, 0.02, 3)).as_matrix()
        world2model[:3, 3] = -np.array([0.5, -0.2, 0.04]) + rng.normal(0.0, 0.004, 3)
        expected = o3d.pipelines.registration.evaluate_registration(cloud, model, 0.006, world2model).fitness
        assert 0.05 < expected < 1.0
        assert fitness(seen, tree, 0.006, world2model) == pytest.approx(expected, abs=1e-9)
