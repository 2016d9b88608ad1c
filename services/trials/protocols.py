"""The paper's three protocols as data: the scene, where the objects go, what the subject is told
and how the trial is judged. Geometry comes from the model library's scenes and objects, so that
the experimenter measures the platform and the partition exactly as the emulator builds them.

- ARAT: the object (``arat_<type>`` scene) on the left, carried onto the raised platform on the
  right (TASK TRANSPORT, destination: the object standing on the platform's centre).
- Box and Blocks: the 7.5 cm block at a random place left of the partition, carried over it
  (TASK TRANSPORT to a point beyond it, ``carry_height_m`` above its top, where it is let go).
- Multi-object: two 7.5 cm blocks ``separation_m`` apart on a line of random direction about
  ``centre_m``; one is named (TASK GRASP_LIFT).
"""

from dataclasses import dataclass, replace

import numpy as np

from ait import msgs
from ait.model_library import Placement, bounding_box, load_object, load_scene, rest_height
from services.trials.scoring import Region

PROTOCOLS = ("arat", "box_and_blocks", "multi_object")
ARAT_OBJECTS = ("cube_25mm", "cube_50mm", "cube_75mm", "cube_100mm", "ball_75mm")
UPRIGHT = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class Layout:
    """Where the experimenter puts things; m, world frame."""

    near_x_m: tuple[float, float] = (0.4, 0.6)  # Box and Blocks: the block's x range
    near_y_m: tuple[float, float] = (0.12, 0.25)  # and its distance left of the partition
    beyond_m: float = 0.15  # the TASK destination this far right of the partition
    carry_height_m: float = 0.12  # and this far above its top
    centre_m: tuple[float, float] = (0.5, 0.0)  # multi-object: the pair's midpoint
    centre_jitter_m: float = 0.05  # uniform, per axis
    separation_m: tuple[float, float] = (0.10, 0.31)  # the paper's range


@dataclass(frozen=True)
class TrialPlan:
    """One trial's set-up, instruction and judgement."""

    scene: str
    spawns: tuple[Placement, ...]  # objects to put anew after loading the scene (removed first)
    action: int  # task_t.ACTION_*
    target: str
    destination_m: tuple[float, float, float]  # TASK's; zeros when the action has none
    goal: str  # scoring.GOALS
    region: Region
    rest_height_m: float  # the target's
    others: tuple[str, ...] = ()


def plan_trial(protocol: str, obj: str, layout: Layout, rng: np.random.Generator) -> TrialPlan:
    """The next trial of ``protocol``; ``obj``: ARAT's object type, multi-object's block to name
    ("" picks one at random), unused by Box and Blocks."""
    if protocol == "arat":
        return _arat(obj)
    if protocol == "box_and_blocks":
        return _box_and_blocks(layout, rng)
    return _multi_object(obj, layout, rng)


def near_side(plan: TrialPlan, layout: Layout, rng: np.random.Generator) -> Placement:
    """Box and Blocks: the block put back at a random place left of the partition."""
    scene = load_scene(plan.scene)
    x = rng.uniform(*layout.near_x_m)
    y = scene.placement("partition").position_m[1] + rng.uniform(*layout.near_y_m)
    return Placement(plan.target, scene.placement(plan.target).type_name, (x, y, plan.rest_height_m), UPRIGHT)


def multi_object_blocks() -> tuple[str, ...]:
    return tuple(p.name for p in load_scene("multi_object").instances if p.type_name != "table")


def _arat(obj: str) -> TrialPlan:
    scene_name = f"arat_{obj}"
    scene = load_scene(scene_name)
    target = next(p for p in scene.instances if p.type_name == obj)
    lower, upper = _footprint(scene.placement("platform"))
    height = rest_height(load_object(obj))
    centre = (lower[:2] + upper[:2]) / 2
    return TrialPlan(scene_name, (), msgs.task_t.ACTION_TRANSPORT, target.name,
                     (float(centre[0]), float(centre[1]), float(upper[2] + height)), "place",
                     Region(_xy(lower), _xy(upper), top_z_m=float(upper[2])), height)


def _box_and_blocks(layout: Layout, rng: np.random.Generator) -> TrialPlan:
    scene = load_scene("box_and_blocks")
    block = scene.placement("block")
    lower, upper = _footprint(scene.placement("partition"))
    destination = (float((lower[0] + upper[0]) / 2), float(lower[1] - layout.beyond_m),
                   float(upper[2] + layout.carry_height_m))
    far_side = Region(top_z_m=float(upper[2]), far_y_m=float(lower[1]))
    plan = TrialPlan("box_and_blocks", (), msgs.task_t.ACTION_TRANSPORT, block.name, destination, "transfer",
                     far_side, rest_height(load_object(block.type_name)))
    return replace(plan, spawns=(near_side(plan, layout, rng),))


def _multi_object(obj: str, layout: Layout, rng: np.random.Generator) -> TrialPlan:
    scene = load_scene("multi_object")
    blocks = [p for p in scene.instances if p.type_name != "table"]
    names = [b.name for b in blocks]
    target = obj or names[int(rng.integers(len(names)))]
    direction = rng.uniform(0.0, np.pi)
    half = rng.uniform(*layout.separation_m) / 2 * np.array([np.cos(direction), np.sin(direction)])
    centre = np.array(layout.centre_m) + rng.uniform(-layout.centre_jitter_m, layout.centre_jitter_m, 2)
    spawns = tuple(Placement(b.name, b.type_name, (*_xy(centre + sign * half), b.position_m[2]), UPRIGHT)
                   for b, sign in zip(blocks, (1.0, -1.0)))
    target_block = blocks[names.index(target)]
    return TrialPlan("multi_object", spawns, msgs.task_t.ACTION_GRASP_LIFT, target, (0.0, 0.0, 0.0), "lift",
                     Region(), rest_height(load_object(target_block.type_name)),
                     others=tuple(n for n in names if n != target))


def _footprint(placement: Placement) -> tuple[np.ndarray, np.ndarray]:
    """World corners of a fixture's axis-aligned box."""
    lower, upper = bounding_box(load_object(placement.type_name), placement.orientation)
    return np.asarray(placement.position_m) + lower, np.asarray(placement.position_m) + upper


def _xy(point: np.ndarray) -> tuple[float, float]:
    return float(point[0]), float(point[1])
