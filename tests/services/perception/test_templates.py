"""Templates from the model library: surfaces of the primitives, yaw steps by symmetry, height maps
against hand-worked values, and the disk cache rebuilt when the library or the parameters change."""

import math

import numpy as np
import pytest

from ait.model_library import load_object
from services.perception.templates import (
    TemplateParams,
    build_templates,
    cache_path,
    load_templates,
    recognisable_types,
    surface_points,
    yaw_steps,
)
from tests.fixtures.model_library import LibraryCopy

CUBES = TemplateParams(types=("cube_50mm", "ball_75mm"))


def test_yaw_steps_cover_one_period_of_the_symmetry():
    assert yaw_steps(math.pi / 2, math.radians(5)) == pytest.approx(np.radians(np.arange(0, 90, 5)))
    assert yaw_steps(math.pi / 2, math.radians(40)) == pytest.approx(np.radians([0, 30, 60])), "evenly, at most 40"
    assert yaw_steps(0.0, math.radians(5)).tolist() == [0.0], "any yaw: one template"


@pytest.mark.parametrize("type_name, on_surface", [
    ("cube_50mm", lambda p: np.max(np.abs(p), axis=1) - 0.025),
    ("ball_75mm", lambda p: np.linalg.norm(p, axis=1) - 0.0375),
    ("soda_can", lambda p: np.maximum(np.linalg.norm(p[:, :2], axis=1) - 0.033, np.abs(p[:, 2]) - 0.061)),
])
def test_surface_points_lie_on_the_primitive_with_outward_normals(type_name, on_surface):
    points, normals = surface_points(load_object(type_name), 0.003)
    assert np.abs(on_surface(points)) == pytest.approx(0, abs=1e-9)
    assert np.linalg.norm(normals, axis=1) == pytest.approx(1)
    assert np.all(np.einsum("ij,ij->i", points, normals) > 0), "convex and centred: outward means away from 0"


def test_a_cube_surface_is_sampled_evenly():
    points, _ = surface_points(load_object("cube_50mm"), 0.005)
    assert len(points) == 6 * 10 * 10  # 5 cm faces in 5 mm cells
    top = points[np.isclose(points[:, 2], 0.025)]
    assert sorted(set(np.round(top[:, 0], 4))) == pytest.approx(np.arange(-0.0225, 0.023, 0.005))


def test_the_movable_types_of_distinct_geometry_are_recognisable():
    types = recognisable_types()
    assert {"cube_25mm", "cube_50mm", "cube_75mm", "cube_100mm", "ball_75mm", "soda_can"} <= set(types)
    assert not {"table", "door", "partition", "release_platform"} & set(types), "fixtures and articulated"
    assert "cube_75mm_yellow" not in types, "looks like cube_75mm in depth"


def test_height_maps_of_a_cube_and_a_ball():
    templates = build_templates(params=CUBES)
    assert templates.types == ("cube_50mm", "ball_75mm")
    assert templates.type_index.tolist() == [0] * 18 + [1], "18 yaws over the cube's 90 deg, 1 for the ball"
    assert templates.top_m == pytest.approx([0.05] * 18 + [0.075], abs=1e-3)
    c = templates.grid_cells // 2
    cube, ball = 0, 18
    assert templates.upper_lo_m[cube, c, c] == templates.upper_hi_m[cube, c, c] == pytest.approx(0.05)
    assert templates.lower_hi_m[cube, c, c] == pytest.approx(0.0, abs=1e-9), "its bottom on the table"
    edge = c + 5  # the face at x = 2.5 cm: the top beside the table
    assert (templates.upper_lo_m[cube, edge, c], templates.upper_hi_m[cube, edge, c]) == pytest.approx((0, 0.05))
    assert templates.upper_hi_m[cube, c + 7, c] == 0 and np.isinf(templates.lower_lo_m[cube, c + 7, c])
    # the ball over the cell 3 cells (1.5 cm) out: sqrt(0.0375^2 - r^2) above and below its centre
    rim = [0.0375 + sign * math.sqrt(0.0375 ** 2 - r ** 2)
           for sign, r in ((1, 0.02), (1, 0.01), (-1, 0.01), (-1, 0.02))]
    lows_highs = (templates.upper_lo_m[ball, c + 3, c], templates.upper_hi_m[ball, c + 3, c],
                  templates.lower_lo_m[ball, c + 3, c], templates.lower_hi_m[ball, c + 3, c])
    assert lows_highs == pytest.approx(rim, abs=0.002)
    [turned] = np.flatnonzero(np.isclose(templates.yaw_rad, math.radians(45)))
    assert templates.upper_lo_m[turned, edge, c] == pytest.approx(0.05), "turned 45 deg, a corner 3.5 cm out on x"


def test_templates_are_cached_by_content_and_rebuilt_when_the_library_or_the_parameters_change(tmp_path):
    library = LibraryCopy.make(tmp_path / "library")
    cache = tmp_path / "cache"
    first = cache_path(library.folder, CUBES, cache)
    loaded = load_templates(library.folder, CUBES, cache)
    assert list(cache.iterdir()) == [first]
    for name, value in vars(build_templates(library.folder, CUBES)).items():
        assert np.array_equal(getattr(loaded, name), value), name
    assert cache_path(LibraryCopy.make(tmp_path / "same").folder, CUBES, cache) == first, "keyed by content"
    assert cache_path(library.folder, TemplateParams(types=("cube_50mm",)), cache) != first
    taller = LibraryCopy.make(tmp_path / "taller")  # a new folder: the model library reads each once per process
    taller.edit("objects", "cube_50mm", lambda data: data["geometry"][0].update(size_m=[0.05, 0.05, 0.06]))
    second = cache_path(taller.folder, CUBES, cache)
    assert second != first
    assert load_templates(taller.folder, CUBES, cache).top_m[0] == pytest.approx(0.06, abs=1e-3)
    assert sorted(cache.iterdir()) == sorted([first, second])
