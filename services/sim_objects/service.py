"""SIMULATION ONLY: a stand-in for perception that reads the emulator's ground truth.

It reports what perception would, as perception would: the movable objects (not the fixtures,
which perception takes for the scene), each detected with a probability per frame, its position
and yaw perturbed by Gaussian noise, as the scene was ``latency_s`` ago. Like perception's
templates it sees every object standing upright, turned only about z and only within its yaw
symmetry (a ball or a can: not at all), so a rolling ball's grasps do not roll with it. An object
missed is kept, with the time it was last seen, for ``keep_s``. Track ids are stable per scene
instance. An object that fell off the table (PyBullet's world has no floor: it falls on) is out of
sight once it has left the lab, as the contract's scene bound says.
"""

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ait import msgs
from ait.model_library.fields import ModelLibraryError
from ait.model_library.objects import load_object
from ait.runtime import Input, ParamError, Periodic, Service, param
from ait.validation import in_scene


@dataclass(frozen=True)
class SimObjectsParams:
    rate_hz: float = param(10.0, "OBJECTS per second (perception's frame rate)")
    latency_s: float = param(0.1, "age of the scene each OBJECTS describes")
    position_noise_m: float = param(0.005, "std of the reported position, per axis")
    yaw_noise_rad: float = param(0.05, "std of the reported yaw")
    detection_probability: float = param(0.95, "chance that an object in the scene is detected in a frame")
    keep_s: float = param(2.0, "a missed object is still reported for this long")

    def __post_init__(self):
        if not 0.0 <= self.detection_probability <= 1.0:
            raise ParamError(f"must be in [0, 1], not {self.detection_probability}", "detection_probability")
        for name in ("latency_s", "position_noise_m", "yaw_noise_rad", "keep_s"):
            if not getattr(self, name) >= 0:
                raise ParamError(f"must not be negative, not {getattr(self, name)}", name)


class SimObjects(Service):
    """OBJECTS from SIM_TRUTH with noise, misses and latency (simulation only)."""

    name = "sim_objects"
    Params = SimObjectsParams
    inputs = (Input("SIM_TRUTH", "on_truth"),)
    outputs = ("OBJECTS",)
    periodic = (Periodic("publish", hz="rate_hz"),)

    def start(self, now: int) -> None:
        self.history: deque[msgs.sim_truth_t] = deque()
        self.track_ids: dict[str, int] = {}
        self.seen: dict[str, msgs.detected_object_t] = {}  # by instance name, the last report of each
        self.ctx.metrics.update(published=0, missed=0)

    def on_truth(self, msg: msgs.sim_truth_t, now: int) -> None:
        self.history.append(msg)

    def publish(self, now: int, dt: float) -> None:
        snapshot = self._as_of(now - round(self.params.latency_s * 1e6))
        if snapshot is None:
            return
        for obj in snapshot.objects:
            if not _movable(obj.type) or not in_scene(obj.position):
                continue
            if self.ctx.rng.random() < self.params.detection_probability:
                self.seen[obj.name] = self._detected(obj, snapshot.utime)
            else:
                self.ctx.metrics["missed"] += 1
        keep_us = self.params.keep_s * 1e6
        self.seen = {name: o for name, o in self.seen.items() if snapshot.utime - o.last_seen_utime <= keep_us}
        out = msgs.objects_t()
        out.utime, out.frame_utime, out.stale = now, snapshot.utime, False
        out.objects = sorted(self.seen.values(), key=lambda o: o.track_id)
        out.num_objects = len(out.objects)
        self.ctx.publish("OBJECTS", out)
        self.ctx.metrics["published"] += 1

    def _as_of(self, utime: int) -> msgs.sim_truth_t | None:
        """The newest snapshot no newer than ``utime``; older ones are dropped."""
        while len(self.history) > 1 and self.history[1].utime <= utime:
            self.history.popleft()
        return self.history[0] if self.history and self.history[0].utime <= utime else None

    def _detected(self, obj: msgs.sim_object_t, utime: int) -> msgs.detected_object_t:
        p, rng = self.params, self.ctx.rng
        out = msgs.detected_object_t()
        out.track_id = self.track_ids.setdefault(obj.name, len(self.track_ids))
        out.type = obj.type
        out.position = (np.array(obj.position) + p.position_noise_m * rng.standard_normal(3)).tolist()
        yaw = seen_yaw(obj.orientation, load_object(obj.type).symmetry.yaw_period_rad,
                       p.yaw_noise_rad * rng.standard_normal())
        out.orientation = Rotation.from_euler("z", yaw).as_quat().tolist()
        out.score = 1.0
        out.last_seen_utime = utime
        return out


def seen_yaw(orientation_xyzw, yaw_period_rad: float, noise_rad: float) -> float:
    """The yaw perception would fit: that of the object's axis after its most upright one (its x
    axis when it stands upright), within one symmetry period; 0 when any yaw looks the same."""
    axes = Rotation.from_quat(orientation_xyzw).as_matrix()  # columns: the object's axes in the world
    up = int(np.argmax(np.abs(axes[2])))
    side = axes[:, (up + 1) % 3]
    yaw = math.atan2(side[1], side[0]) + noise_rad
    return yaw % yaw_period_rad if yaw_period_rad else 0.0


def _movable(type_name: str) -> bool:
    try:
        return not load_object(type_name).fixed
    except ModelLibraryError:
        return False
