"""Depth templates of the model library's objects, made from their primitives and cached on disk.

A template is a depth image from a virtual camera straight above the table, looking down
(orthographic): the table is found in every frame, so the points of a candidate can be put in that
camera too, and then what an object looks like depends only on its type and its yaw, not on where it
stands or where the rig's camera is. Every object stands in its resting pose (the object frame
upright, ``rest_height`` above the table), so one template per yaw step covers it; a symmetric
object needs steps over one period of its symmetry only (a cube 90 deg, a can one template).

Each template cell holds the heights of the object's upper and of its lower surface (the lower one
is seen from the side where the object widens upward: a ball's lower half, a bowl's outer wall),
each as the range over the cell's neighbours, which absorbs the sampling of the cell grid. Outside
the footprint the upper surface is the table (height 0), so that a side, which joins the top to the
table at the footprint's edge, matches too.

The templates are cached in one ``.npz`` named by a hash of the library's object files and the
parameters: a change of either makes a new file, never a stale match.
"""

import functools
import hashlib
import math
import os
from dataclasses import astuple, dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage
from scipy.spatial.transform import Rotation

from ait.model_library import (
    Box,
    Cylinder,
    ObjectModel,
    Shape,
    Sphere,
    all_shapes,
    load_object,
    object_types,
    rest_height,
)
from ait.model_library.files import library_folder

CACHE_ENV_VAR = "AIT_TEMPLATE_CACHE"
FORMAT = 2  # of the cache file: bump when its contents change meaning
GOLDEN_ANGLE_RAD = math.pi * (3 - math.sqrt(5))


@dataclass(frozen=True)
class TemplateParams:
    cell_m: float = 0.005  # the virtual camera's pixel: about the rig camera's point spacing at 320x240
    yaw_step_rad: float = math.radians(5)  # refinement takes the pose the rest of the way
    surface_spacing_m: float = 0.0015  # surface samples rasterised into the cells: several per cell
    model_spacing_m: float = 0.003  # surface samples ICP fits to: finer than the camera's points
    neighbourhood_cells: int = 1  # each cell's height range covers this many cells around it
    types: tuple[str, ...] | None = None  # None: every movable object type of distinct geometry


@dataclass(frozen=True, eq=False)
class Templates:
    """The templates of several object types; template k is of type ``types[type_index[k]]``."""

    cell_m: float
    types: tuple[str, ...]
    yaw_period_rad: np.ndarray  # (T,) per type; 0: any yaw looks the same
    rest_height_m: np.ndarray  # (T,) object frame above the table, resting
    type_index: np.ndarray  # (K,)
    yaw_rad: np.ndarray  # (K,)
    top_m: np.ndarray  # (K,) height of the object's top above the table
    upper_lo_m: np.ndarray  # (K, G, G) range of the upper surface's height about each cell
    upper_hi_m: np.ndarray
    lower_lo_m: np.ndarray  # (K, G, G) likewise the lower surface's; +inf / -inf where there is none
    lower_hi_m: np.ndarray
    model_points_m: np.ndarray  # (M, 3) surface samples of every type, object frame, for ICP
    model_normals: np.ndarray  # (M, 3) outward unit normals
    model_offsets: np.ndarray  # (T + 1,) type t's samples are rows model_offsets[t] .. model_offsets[t + 1]

    @property
    def grid_cells(self) -> int:
        return self.upper_lo_m.shape[1]

    def model(self, type_index: int) -> tuple[np.ndarray, np.ndarray]:
        """Surface points and normals of one type, object frame."""
        rows = slice(self.model_offsets[type_index], self.model_offsets[type_index + 1])
        return self.model_points_m[rows], self.model_normals[rows]


def default_cache_dir() -> Path:
    """``$AIT_TEMPLATE_CACHE``, else ``$XDG_CACHE_HOME/ait/templates`` (``~/.cache`` by default)."""
    if os.environ.get(CACHE_ENV_VAR):
        return Path(os.environ[CACHE_ENV_VAR])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "ait" / "templates"


def load_templates(library: str | Path | None = None, params: TemplateParams = TemplateParams(),
                   cache_dir: str | Path | None = None) -> Templates:
    """The templates of ``library`` (see ``library_folder``), from the cache, built and cached
    first when there is none for this library and these parameters; once per process."""
    return _load(library_folder(library), params, Path(cache_dir or default_cache_dir()).resolve())


def cache_path(library: str | Path | None = None, params: TemplateParams = TemplateParams(),
               cache_dir: str | Path | None = None) -> Path:
    """Where the templates of this library and these parameters are cached."""
    folder = library_folder(library)
    digest = hashlib.sha256(repr((FORMAT, astuple(params))).encode())
    for path in sorted((folder / "objects").glob("*.yaml")):  # the shared parts too: files extend them
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return Path(cache_dir or default_cache_dir()) / f"templates-{digest.hexdigest()[:20]}.npz"


@functools.cache
def _load(folder: Path, params: TemplateParams, cache_dir: Path) -> Templates:
    path = cache_path(folder, params, cache_dir)
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.partial.npz")  # rename: readers never see half a file
        np.savez_compressed(partial, **vars(build_templates(folder, params)))
        partial.replace(path)
    with np.load(path) as stored:
        arrays = dict(stored)
    return Templates(**arrays | {"cell_m": float(arrays["cell_m"]), "types": tuple(arrays["types"].tolist())})


def recognisable_types(library: str | Path | None = None) -> tuple[str, ...]:
    """The movable object types without links, one per geometry: types that differ only in colour
    (the yellow cube) look the same in depth, so the first by name stands for them all."""
    chosen: dict[tuple, str] = {}
    for name in object_types(library):
        model = load_object(name, library)
        if not model.fixed and not model.links:
            chosen.setdefault(model.geometry, name)
    return tuple(chosen.values())


def build_templates(library: str | Path | None = None, params: TemplateParams = TemplateParams()) -> Templates:
    """The templates of the library's types (``params.types``, or every recognisable one)."""
    types = params.types or recognisable_types(library)
    models = [load_object(name, library) for name in types]
    surfaces = [surface_points(model, params.surface_spacing_m) for model in models]
    reach_m = max(np.linalg.norm(points[:, :2], axis=1).max() for points, _ in surfaces)
    half = math.ceil(reach_m / params.cell_m) + params.neighbourhood_cells + 1
    rows = []
    for t, (model, (points, _)) in enumerate(zip(models, surfaces)):
        lifted = points + (0.0, 0.0, rest_height(model))
        for yaw in yaw_steps(model.symmetry.yaw_period_rad, params.yaw_step_rad):
            turned = Rotation.from_euler("z", yaw).apply(lifted)
            rows.append((t, yaw, turned[:, 2].max(), *_height_maps(turned, params.cell_m, half,
                                                                    params.neighbourhood_cells)))
    fit = [surface_points(model, params.model_spacing_m) for model in models]
    columns = list(zip(*rows))
    return Templates(
        cell_m=params.cell_m, types=tuple(types),
        yaw_period_rad=np.array([model.symmetry.yaw_period_rad for model in models]),
        rest_height_m=np.array([rest_height(model) for model in models]),
        type_index=np.array(columns[0]), yaw_rad=np.array(columns[1]), top_m=np.array(columns[2]),
        **{name: np.array(maps) for name, maps in zip(
            ("upper_lo_m", "upper_hi_m", "lower_lo_m", "lower_hi_m"), columns[3:])},
        model_points_m=np.vstack([points for points, _ in fit]),
        model_normals=np.vstack([normals for _, normals in fit]),
        model_offsets=np.cumsum([0, *(len(points) for points, _ in fit)]))


def yaw_steps(period_rad: float, step_rad: float) -> np.ndarray:
    """Yaws one period apart at most ``step_rad`` apart, from 0; one yaw when any yaw looks the same."""
    if period_rad == 0:
        return np.zeros(1)
    count = math.ceil(period_rad / step_rad - 1e-9)
    return period_rad * np.arange(count) / count


def _height_maps(points_m: np.ndarray, cell_m: float, half: int, neighbourhood: int) -> tuple[np.ndarray, ...]:
    """The upper and lower surface's height ranges on a (2 half + 1)^2 grid centred on the object
    frame's origin (rows along x, columns along y)."""
    size = 2 * half + 1
    cells = np.round(points_m[:, :2] / cell_m).astype(int) + half
    flat = np.ravel_multi_index(cells.T, (size, size))
    upper, lower = np.full(size * size, -np.inf), np.full(size * size, np.inf)
    np.maximum.at(upper, flat, points_m[:, 2])
    np.minimum.at(lower, flat, points_m[:, 2])
    upper, lower = upper.reshape(size, size), lower.reshape(size, size)
    footprint = np.isfinite(upper)
    upper = np.where(footprint, upper, 0.0)  # beside the object: the table
    window = 2 * neighbourhood + 1
    return (ndimage.minimum_filter(upper, window), ndimage.maximum_filter(upper, window),
            ndimage.minimum_filter(lower, window, mode="constant", cval=np.inf),
            ndimage.maximum_filter(np.where(footprint, lower, -np.inf), window, mode="constant", cval=-np.inf))


def surface_points(model: ObjectModel, spacing_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Points about ``spacing_m`` apart on the surfaces of the model's primitives (links at zero),
    and their outward normals, object frame."""
    points, normals = [], []
    for shape in all_shapes(model):
        local, outward = primitive_surface(shape, spacing_m)
        turn = Rotation.from_quat(shape.orientation)
        points.append(turn.apply(local) + shape.position_m)
        normals.append(turn.apply(outward))
    return np.vstack(points), np.vstack(normals)


def primitive_surface(shape: Shape, spacing_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Points about ``spacing_m`` apart on one primitive's surface and their normals, shape frame."""
    match shape:
        case Box(size_m=size):
            return _box_surface(np.asarray(size), spacing_m)
        case Sphere(radius_m=radius):
            count = math.ceil(4 * math.pi * radius ** 2 / spacing_m ** 2)
            i = np.arange(count) + 0.5
            polar, azimuth = np.arccos(1 - 2 * i / count), GOLDEN_ANGLE_RAD * i
            normals = np.column_stack([np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar),
                                       np.cos(polar)])
            return radius * normals, normals
        case Cylinder(radius_m=radius, length_m=length):
            return _cylinder_surface(radius, length, spacing_m)
    raise TypeError(f"no surface for a {type(shape).__name__}")


def _box_surface(size_m: np.ndarray, spacing_m: float) -> tuple[np.ndarray, np.ndarray]:
    points, normals = [], []
    for axis in range(3):
        u_axis, v_axis = [a for a in range(3) if a != axis]
        u, v = np.meshgrid(_centred_steps(size_m[u_axis], spacing_m), _centred_steps(size_m[v_axis], spacing_m))
        for sign in (-1.0, 1.0):
            face = np.zeros((u.size, 3))
            face[:, u_axis], face[:, v_axis], face[:, axis] = u.ravel(), v.ravel(), sign * size_m[axis] / 2
            points.append(face)
            normals.append(np.tile(np.eye(3)[axis] * sign, (u.size, 1)))
    return np.vstack(points), np.vstack(normals)


def _cylinder_surface(radius_m: float, length_m: float, spacing_m: float) -> tuple[np.ndarray, np.ndarray]:
    around = np.arange(math.ceil(2 * math.pi * radius_m / spacing_m)) * spacing_m / radius_m
    angle, z = np.meshgrid(around, _centred_steps(length_m, spacing_m))
    radial = np.column_stack([np.cos(angle.ravel()), np.sin(angle.ravel()), np.zeros(angle.size)])
    side = radial * radius_m + np.column_stack([np.zeros((angle.size, 2)), z.ravel()])
    count = math.ceil(math.pi * radius_m ** 2 / spacing_m ** 2)
    i = np.arange(count)
    r, a = radius_m * np.sqrt((i + 0.5) / count), GOLDEN_ANGLE_RAD * i
    disc = np.column_stack([r * np.cos(a), r * np.sin(a), np.zeros(count)])
    caps = [disc + (0.0, 0.0, sign * length_m / 2) for sign in (-1.0, 1.0)]
    cap_normals = [np.tile((0.0, 0.0, sign), (count, 1)) for sign in (-1.0, 1.0)]
    return np.vstack([side, *caps]), np.vstack([radial, *cap_normals])


def _centred_steps(length_m: float, spacing_m: float) -> np.ndarray:
    """Cell centres of ``length_m`` split into cells at most ``spacing_m`` long, about 0."""
    count = math.ceil(length_m / spacing_m)
    return ((np.arange(count) + 0.5) / count - 0.5) * length_m
