"""Autonomy infused teleoperation: one decision per user command, from the hand's pose, the user's
command, the objects perception sees and what the hand feels.

Each cycle: the posterior over the objects (``intent``) picks G*; the capture envelopes of G*'s
grasps that the arm can reach with the preshaped fingers clear of the fixtures (``envelopes``; c_kin
from the batched IK and ``clearance``) give the automated pose A
(of the cheapest grasp, or of the one the hand is headed for while it stays on offer) and the
progress t; alpha follows from I = 1 - t (``arbitration``), unless the user has broken
away; D = (1 - alpha) A + alpha U, with U the pose the user's velocity leads to. The servo's pose
gain turns D into the blended twist (1 - alpha) k (A - E) + alpha v_u when U = E + v_u / k, which is
why the look-ahead is the inverse of that gain. Without a goal, a grasp in reach or objects (stale
or none), alpha is 1: no motion toward a phantom.

c_kin is the one costly part (an IK batch, 2-5 ms, for an object new or moved): ``decide`` takes
it as last checked and ``check_reach`` works out what it could not, once the command's target is out,
so a check is one command late and never delays a target.
"""

import functools
from dataclasses import dataclass, field

import numpy as np

from ait import quaternions
from ait.model_library.fields import ModelLibraryError
from ait.model_library.objects import Grasp, load_object
from ait.robot.description import RobotDescription
from ait.robot.fingers import preshape_points
from ait.robot.ik import solve_grasp_poses
from services.assist import vectors
from services.assist.arbitration import BreakAway, arbitration_alpha, blend
from services.assist.clearance import fingers_clear, fixtures_below
from services.assist.envelopes import Envelope, in_envelope, progress, ranked, world_envelopes
from services.assist.hand_assist import HandAction, HandAssist, preset_of
from services.assist.intent import goal_posterior
from services.assist.params import AssistParams
from services.assist.vectors import Vec3


@dataclass(frozen=True)
class SeenObject:
    """One object of OBJECTS."""

    track_id: int
    type: str
    position_m: np.ndarray
    orientation_xyzw: np.ndarray


@dataclass(frozen=True, eq=False)
class Decision:
    """What to send: the blended pose D (None: no assistance, the user's velocity as it is), the
    hand action, and what ASSIST_STATUS reports."""

    position_m: np.ndarray | None
    orientation_xyzw: np.ndarray
    hand: HandAction
    goal_track_ids: list[int] = field(default_factory=list)
    goal_probabilities: list[float] = field(default_factory=list)
    chosen_track_id: int = -1
    chosen_grasp: str = ""
    in_envelope: bool = False
    progress: float = 1.0
    alpha: float = 1.0
    breakaway: bool = False


class Autonomy:
    def __init__(self, params: AssistParams, description: RobotDescription, wrist_xyzw: np.ndarray,
                 joint_lower_rad: np.ndarray, joint_upper_rad: np.ndarray):
        self.params = params
        self.description = description
        self.wrist_xyzw = np.asarray(wrist_xyzw, dtype=float)
        self.joint_range = (joint_lower_rad, joint_upper_rad)
        self.hand = HandAssist(params.hand)
        self.breakaway = BreakAway(params.breakaway)
        self.start_m: list[float] | None = None  # S of the trajectory the posterior scores
        self.headed_for: tuple[int, str] | None = None  # (track, grasp) of the last cycle's offer taken
        # track -> (the object as checked, c_kin = 0 by grasp)
        self._reach: dict[int, tuple[SeenObject, dict[str, bool]]] = {}
        self._unchecked: tuple[SeenObject, tuple[Grasp, ...], list[Envelope], np.ndarray] | None = None
        self.fixtures = fixtures_below(params.release_area_m)
        self._finger_points: dict[tuple[float, ...], np.ndarray] = {}  # by preshape, grasp frame

    def decide(self, hand2world: np.ndarray, q: np.ndarray, velocity_m_s: np.ndarray, grasp_velocity: float,
               objects: list[SeenObject] | None, holding: bool, hand_open: bool, dt: float,
               inner_rad: tuple[float, float, float] | None = None) -> Decision:
        hand_m = hand2world[:3, 3].tolist()  # plain floats: the cycle's arithmetic is on 3-vectors
        hand_xyzw = quaternions.from_matrix(hand2world[:3, :3])
        if self.start_m is None or self.hand.just_released:
            self.start_m = hand_m
        if holding and self._over_release_area(hand_m) and grasp_velocity < -self.params.hand.close_threshold:
            return self._releasing(hand_m, grasp_velocity, hand_open, dt)
        goals = [] if holding or not objects else [o for o in objects if _grasps(o.type)]
        if not goals:
            self.headed_for = None
            return self._unassisted(grasp_velocity, holding, hand_open, dt, inner_rad)
        goals_m = [g.position_m.tolist() for g in goals]
        posterior = goal_posterior(self.start_m, hand_m, goals_m, self.params.cost_per_m)
        ids, probabilities = [g.track_id for g in goals], posterior.tolist()
        chosen = goals[probabilities.index(max(probabilities))]
        offers = self._offers(chosen, hand_m, hand_xyzw, q)
        if not offers:
            self.headed_for = None
            return self._unassisted(grasp_velocity, holding, hand_open, dt, inner_rad, ids, probabilities,
                                    chosen.track_id)
        envelope, grasp = self._kept(chosen.track_id, offers)
        t = min(max(progress(envelope, hand_m), 0.0), 1.0)
        broken = self._broken_away(velocity_m_s, vectors.difference(envelope.grasp_m, hand_m), hand_m, dt)
        alpha = 1.0 if broken else arbitration_alpha(1.0 - t, self.params.arbitration_slope, self.params.alpha_min)
        user_m = [x + float(v) * self.params.user_lookahead_s for x, v in zip(hand_m, velocity_m_s)]
        position, orientation = blend(envelope.grasp_m, envelope.orientation_xyzw, user_m, self.wrist_xyzw, alpha)
        inside = in_envelope(envelope, hand_m)
        distance = vectors.distance(envelope.grasp_m, hand_m)
        hand = self.hand.update(grasp_velocity, grasp if inside and not broken else None, distance, holding, hand_open,
                                dt, inner_rad=inner_rad)
        return Decision(position, orientation, hand, ids, probabilities, chosen.track_id, envelope.name, inside, t,
                        alpha, broken)

    def _kept(self, track_id: int, offers: list[tuple[Envelope, Grasp]]) -> tuple[Envelope, Grasp]:
        """The grasp the hand is already headed for while it is still on offer, else the cheapest.
        Near the grasp every turn of a cube's top grasp costs about nothing (c_tran = t is about 0
        whatever c_rot), and a fresh choice each cycle flipped the wrist's target by a quarter turn
        back and forth just as the hand closed."""
        kept = next((offer for offer in offers if (track_id, offer[0].name) == self.headed_for), offers[0])
        self.headed_for = (track_id, kept[0].name)
        return kept

    def _over_release_area(self, hand_m: list[float]) -> bool:
        area = self.params.release_area_m
        return area is not None and all(low <= x <= high for low, x, high in zip(area[0], hand_m, area[1]))

    def _releasing(self, hand_m: list[float], grasp_velocity: float, hand_open: bool, dt: float) -> Decision:
        """Above the release area, once the user signals open: the hand held where it is and the
        object let go of at once (until then the user moves it freely over the area)."""
        hand = self.hand.update(grasp_velocity, None, np.inf, True, hand_open, dt, quick_release=True)
        return Decision(np.array(hand_m), self.wrist_xyzw, hand, alpha=0.0)

    def _unassisted(self, grasp_velocity: float, holding: bool, hand_open: bool, dt: float,
                    inner_rad: tuple[float, float, float] | None, ids=(), probabilities=(),
                    chosen: int = -1) -> Decision:
        hand = self.hand.update(grasp_velocity, None, np.inf, holding, hand_open, dt, inner_rad=inner_rad)
        return Decision(None, self.wrist_xyzw, hand, list(ids), list(probabilities), chosen,
                        breakaway=self.breakaway.broken)

    def _offers(self, chosen: SeenObject, hand_m: list[float], hand_xyzw: np.ndarray,
                q: np.ndarray) -> list[tuple[Envelope, Grasp]]:
        """The grasps of G* within the cost threshold, in reach, cheapest first."""
        grasps = _grasps(chosen.type)
        envelopes = _envelopes(chosen.type, tuple(chosen.position_m.tolist()), tuple(chosen.orientation_xyzw.tolist()))
        feasible = self._feasible(chosen, grasps, envelopes, q)
        by_name = dict(zip((g.name for g in grasps), grasps))
        return [(e, by_name[e.name]) for _, e in ranked(envelopes, hand_m, hand_xyzw, feasible,
                                                        self.params.grasp_cost_threshold, self.params.costs)]

    def _feasible(self, chosen: SeenObject, grasps: tuple[Grasp, ...], envelopes: list[Envelope],
                  q: np.ndarray) -> list[bool]:
        """c_kin = 0 of each grasp as last checked (a grasp never checked is not offered yet); an
        object new, moved or turned is left for ``check_reach``."""
        checked, reach = self._reach.get(chosen.track_id, (None, {}))
        if checked is None or self._moved(checked, chosen) or any(g.name not in reach for g in grasps):
            self._unchecked = (chosen, grasps, envelopes, q.copy())
        return [reach.get(g.name, False) for g in grasps]

    def check_reach(self) -> None:
        """c_kin of the grasps the last decision took unchecked: a pose the arm reaches from where it
        was (all of an object's grasps in one IK batch) with the preshaped fingers clear of the fixtures."""
        if self._unchecked is None:
            return
        chosen, grasps, envelopes, q = self._unchecked
        self._unchecked = None
        goals = _poses(envelopes)
        reached, _ = solve_grasp_poses(self.description, goals, q, *self.joint_range, self.params.ik)
        self._reach[chosen.track_id] = (chosen, {grasp.name: bool(ok) and self._clear(grasp, goal)
                                                 for grasp, ok, goal in zip(grasps, reached, goals)})

    def _moved(self, checked: SeenObject, now: SeenObject) -> bool:
        return (vectors.distance(checked.position_m.tolist(), now.position_m.tolist()) > self.params.replan_m
                or quaternions.angle(checked.orientation_xyzw.tolist(), now.orientation_xyzw.tolist())
                > self.params.replan_rad)

    def _clear(self, grasp: Grasp, grasp2world: np.ndarray) -> bool:
        preset = preset_of(grasp)
        if preset not in self._finger_points:
            self._finger_points[preset] = preshape_points(self.description, preset[:3], preset[3])
        return fingers_clear(self._finger_points[preset], grasp2world, self.fixtures, self.params.finger_clearance_m)

    def _broken_away(self, velocity_m_s: Vec3, to_grasp_m: Vec3, hand_m: list[float], dt: float) -> bool:
        was = self.breakaway.broken
        broken = self.breakaway.update(velocity_m_s, to_grasp_m, dt)
        if broken and not was:
            self.start_m = hand_m  # a new trajectory: the posterior forgets the one given up
        return broken


@functools.cache  # the library is read once per process, like load_object's own cache
def _grasps(type_name: str) -> tuple[Grasp, ...]:
    """The grasps of an object that moves as a whole (a door's lever grasp moves with the lever);
    none for a fixture or a type the model library does not have."""
    try:
        model = load_object(type_name)
    except ModelLibraryError:
        return ()
    return () if model.fixed else tuple(g for g in model.grasps if g.link == "base")


@functools.lru_cache(maxsize=16)
def _envelopes(type_name: str, position_m: tuple[float, ...], orientation_xyzw: tuple[float, ...]) -> list[Envelope]:
    """The envelopes of an object at this pose, worked out once for as long as it stays there: the
    objects' poses change with each OBJECTS (5-10 Hz), the commands come at 33-50 Hz. A few poses
    are kept, one for each object G* moves between."""
    return world_envelopes(_grasps(type_name), position_m, orientation_xyzw)


def _poses(envelopes: list[Envelope]) -> np.ndarray:
    """The envelopes' grasp2world (n, 4, 4)."""
    poses = np.zeros((len(envelopes), 4, 4))
    poses[:, :3, :3] = [quaternions.to_matrix(e.orientation_xyzw) for e in envelopes]
    poses[:, :3, 3] = [e.grasp_m for e in envelopes]
    poses[:, 3, 3] = 1.0
    return poses
