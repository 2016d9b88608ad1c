"""Each candidate matched against the depth templates: the best-fitting types and coarse poses.

The candidate's points go into the templates' virtual camera above the table (the table frame),
centred on the candidate's box, and every template of a plausible type is tried at a few shifts of a
cell about that centre. The height of a candidate's top already tells most types apart (the ARAT
cubes differ by 2.5 cm), so only the templates whose top is within ``height_window_m`` of it are
tried; that also makes an object taller or shorter than every known type unknown at once.

A template's score is the product of two fractions: the candidate's points that lie on its
surfaces, and the cells of its footprint's interior that some point covers. The first rejects a
template smaller than the object or of another shape (the ball's dome misses a cube's corners, a
cube's flat top misses most of the dome); the second one larger than the object at the same height.
The interior leaves out the footprint's edge, where the camera often returns nothing (the depth
jumps to the table), and the cells whose top is below the plane stage's margin (a bowl's floor),
which never reach a candidate.

The best few types go on to refinement rather than the best one: where the hand hides part of an
object, coverage favours a smaller footprint (a cube's hidden corner looks like the ball), while the
model fitted by ICP still tells them apart.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ait.runtime.params import param
from services.perception.plane import Plane
from services.perception.segment import Candidate
from services.perception.templates import Templates


@dataclass(frozen=True)
class RecognitionParams:
    height_window_m: float = param(0.015, "a candidate's top against a template's: noise and the hand's shadow")
    tolerance_m: float = param(0.01, "a point this close to a surface is on it (6 mm quantisation at 1.5 m)")
    search_cells: int = param(2, "shifts tried about the candidate's centre, each way, in cells")
    min_score: float = param(0.2, "below this a match is not refined (the hand may hide most of a top)")
    visible_above_m: float = param(0.012, "the plane stage's margin: no lower point reaches a candidate")
    hypotheses: int = param(3, "types handed on to refinement, which keeps the one the model fits best")
    max_points: int = param(300, "a candidate's points scored, evenly taken (a large fixture has thousands)")


@dataclass(frozen=True, eq=False)
class Match:
    """A candidate's best template: its type, and its pose on the table (table frame)."""

    type_index: int  # into Templates.types
    yaw_rad: float
    xy_m: np.ndarray  # (2,) object frame origin, table frame
    score: float  # 0..1


def table2world_from_plane(table: Plane) -> np.ndarray:
    """The table frame (4, 4): z along the table's normal, x the world's x laid on the table, origin
    where the normal through the world origin meets it; its z is a point's height above the table."""
    x = np.array([1.0, 0.0, 0.0]) - table.normal[0] * table.normal
    x /= np.linalg.norm(x)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([x, np.cross(table.normal, x), table.normal])
    pose[:3, 3] = -table.offset_m * table.normal
    return pose


def recognise(candidate: Candidate, table2world: np.ndarray, templates: Templates,
              params: RecognitionParams = RecognitionParams()) -> list[Match]:
    """The best template of each type that scores ``min_score``, best first, ``hypotheses`` at the
    most; none when no known type fits."""
    near = np.flatnonzero(np.abs(templates.top_m - candidate.height_m) <= params.height_window_m)
    if near.size == 0:
        return []
    points_m = candidate.points_m[::math.ceil(len(candidate.points_m) / params.max_points)]
    local = (points_m - table2world[:3, 3]) @ table2world[:3, :3]
    centre = ((candidate.centre_m - table2world[:3, 3]) @ table2world[:3, :3])[:2]
    size, s, tol = templates.grid_cells, params.search_cells, params.tolerance_m
    cells = np.round((local[:, :2] - centre) / templates.cell_m).astype(int) + size // 2
    seen = np.zeros((size + 2 * s, size + 2 * s), bool)
    on_grid = np.all((cells >= -s) & (cells < size + s), axis=1)
    seen[tuple((cells[on_grid] + s).T)] = True
    seen = ndimage.binary_dilation(seen, np.ones((3, 3), bool))  # the gaps between the camera's points
    upper_lo, upper_hi = templates.upper_lo_m[near] - tol, templates.upper_hi_m[near] + tol
    lower_lo, lower_hi = templates.lower_lo_m[near] - tol, templates.lower_hi_m[near] + tol
    interior = templates.upper_lo_m[near] > params.visible_above_m
    best, shift = np.full(near.size, -1.0), np.zeros((near.size, 2))
    for a in range(-s, s + 1):
        for b in range(-s, s + 1):
            i, j = cells[:, 0] - a, cells[:, 1] - b
            valid = (i >= 0) & (i < size) & (j >= 0) & (j < size)
            i, j, h = i[valid], j[valid], local[valid, 2]
            on_surface = ((upper_lo[:, i, j] <= h) & (h <= upper_hi[:, i, j])
                          | (lower_lo[:, i, j] <= h) & (h <= lower_hi[:, i, j]))
            covered = (interior & seen[s + a:s + a + size, s + b:s + b + size]).sum(axis=(1, 2))
            scores = on_surface.sum(axis=1) / len(local) * covered / interior.sum(axis=(1, 2))
            better = scores > best
            best[better], shift[better] = scores[better], (a, b)
    order = np.argsort(-best, kind="stable")
    each_type = np.sort(np.unique(templates.type_index[near[order]], return_index=True)[1])  # its best template
    return [Match(int(templates.type_index[near[k]]), float(templates.yaw_rad[near[k]]),
                  centre + shift[k] * templates.cell_m, float(best[k]))
            for k in order[each_type[:params.hypotheses]] if best[k] >= params.min_score]
