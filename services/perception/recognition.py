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

import functools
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
    size, s = templates.grid_cells, params.search_cells
    cells = np.round((local[:, :2] - centre) / templates.cell_m).astype(int) + size // 2
    seen = np.zeros((size + 2 * s, size + 2 * s), bool)
    on_grid = np.all((cells >= -s) & (cells < size + s), axis=1)
    seen[tuple((cells[on_grid] + s).T)] = True
    seen = ndimage.binary_dilation(seen, np.ones((3, 3), bool))  # the gaps between the camera's points
    grids = _flat_grids(templates, params.tolerance_m, params.visible_above_m)
    shifts = _shifts(s)
    # every shift at once: each point's cell in each shifted template (the padding cell, where no
    # surface is, for one off the grid), and the cells of each shifted footprint the points cover
    on_cell = _flat_cells(cells, shifts, size)  # (shifts, points)
    covered_cell = _flat_cells(np.argwhere(seen) - s, shifts, size)  # (shifts, seen cells)
    h = local[:, 2]
    upper_lo, upper_hi, lower_lo, lower_hi = (np.take(grid[near], on_cell, axis=1) for grid in grids[:4])
    on_surface = np.count_nonzero((upper_lo <= h) & (h <= upper_hi) | (lower_lo <= h) & (h <= lower_hi), axis=2)
    covered = np.count_nonzero(np.take(grids[4][near], covered_cell, axis=1), axis=2)  # (K, shifts)
    scores = on_surface / len(local) * covered / grids[5][near, None]
    scores = np.where(np.isnan(scores), -np.inf, scores)  # a template without interior never wins
    best_shift = np.argmax(scores, axis=1)  # the first of the best, in the order the shifts are listed
    best = scores[np.arange(near.size), best_shift]
    shift = np.where(np.isfinite(best)[:, None], shifts[best_shift], 0)
    best = np.where(np.isfinite(best), best, -1.0)
    order = np.argsort(-best, kind="stable")
    each_type = np.sort(np.unique(templates.type_index[near[order]], return_index=True)[1])  # its best template
    return [Match(int(templates.type_index[near[k]]), float(templates.yaw_rad[near[k]]),
                  centre + shift[k] * templates.cell_m, float(best[k]))
            for k in order[each_type[:params.hypotheses]] if best[k] >= params.min_score]


def _flat_cells(cells: np.ndarray, shifts: np.ndarray, size: int) -> np.ndarray:
    """(shifts, cells) flat indices into a size x size grid of the cells (N, 2) less each shift (S, 2),
    size * size (the padding cell) off the grid."""
    i, j = cells[:, 0] - shifts[:, :1], cells[:, 1] - shifts[:, 1:]
    return np.where((i >= 0) & (i < size) & (j >= 0) & (j < size), i * size + j, size * size)


@functools.cache
def _shifts(cells: int) -> np.ndarray:
    """(S, 2) every shift of up to ``cells`` each way, the second coordinate varying fastest."""
    steps = np.arange(-cells, cells + 1)
    return np.stack(np.meshgrid(steps, steps, indexing="ij"), axis=-1).reshape(-1, 2)


@functools.lru_cache(maxsize=8)
def _flat_grids(templates: Templates, tolerance_m: float, visible_above_m: float) -> tuple[np.ndarray, ...]:
    """The templates' surface ranges widened by the tolerance and their footprints' interiors, each
    (K, cells + 1) with a padding cell last that no point is on and no footprint covers, and the
    interiors' sizes (K,): what every candidate is scored against, worked out once."""
    count = len(templates.yaw_rad)

    def flat(grid: np.ndarray, pad: float) -> np.ndarray:
        return np.concatenate([grid.reshape(count, -1), np.full((count, 1), pad)], axis=1)

    interior = templates.upper_lo_m > visible_above_m
    return (flat(templates.upper_lo_m - tolerance_m, np.inf), flat(templates.upper_hi_m + tolerance_m, -np.inf),
            flat(templates.lower_lo_m - tolerance_m, np.inf), flat(templates.lower_hi_m + tolerance_m, -np.inf),
            flat(interior, False), interior.sum(axis=(1, 2)))
