"""The assist service's parameters, each declared once: the service's own and the autonomy's at the
top, the hand assistance, break-away, grasp costs and reach check as sections."""

from dataclasses import dataclass

from ait.robot.ik import IkParams
from ait.runtime.params import ParamError, param
from services.assist.arbitration import BreakAwayParams
from services.assist.envelopes import CostGains
from services.assist.hand_assist import HandAssistParams

MODES = ("dc", "ait")
Corner = tuple[float, float, float]


@dataclass(frozen=True)
class AssistParams:
    mode: str = param("dc", "dc: the user's velocities as they are; ait: autonomy infused teleoperation")
    wrist_pose: str = param("neutral", "named arm pose of the robot description whose wrist orientation is held")
    max_angular_speed: float = param(0.5, "rad/s, speed cap of the wrist's turn to its held or blended orientation")
    compliance_profile: str = param("free", "model-library compliance profile sent to the servo away from objects")
    grasp_profile: str = param("grasp", "compliance profile inside an envelope and while holding")
    objects_timeout_s: float = param(1.0, "OBJECTS older than this count as none")
    steady_reports: int = param(10, "a still object's last reports averaged for its grasp poses (1: none)")
    moved_m: float = param(0.03, "a report this far from an object's average starts the average again")
    release_area_lower_m: Corner = param(
        (0.0, 0.0, 0.0), "lower corner of the world box above the release area (equal corners: none)")
    release_area_upper_m: Corner = param((0.0, 0.0, 0.0), "its upper corner")
    # AIT
    alpha_min: float = param(0.2, "the user's least share of control (per user)")
    arbitration_slope: float = param(6.0, "a of alpha = 1 / (1 + exp(-a (1 - I) + o)): alpha 0.5 at t = 0.23")
    cost_per_m: float = param(10.0, "beta of the max-entropy trajectory cost, per m")
    grasp_cost_threshold: float = param(2.0, "grasps costlier than this (k_t t / (k_r c_rot)) are not offered")
    assist_speed: float = param(0.15, "m/s, speed cap of the blended motion toward D")
    user_lookahead_s: float = param(0.25, "U = E + v_u x this; the inverse of the servo's pose gain")
    replan_m: float = param(0.03, "an object moved this far has its grasps' reach checked again (beyond the "
                                  "scatter of its reports)")
    replan_rad: float = param(0.2, "or turned this far (a tumbling cube can end a quarter turn away)")
    finger_clearance_m: float = param(0.02, "a preshaped finger's centre line stays this far from a fixture")
    hand: HandAssistParams = param(HandAssistParams(), "hand assistance: preshape, close, squeeze, release")
    breakaway: BreakAwayParams = param(BreakAwayParams(), "when the user takes control from the assistance")
    costs: CostGains = param(CostGains(), "weights of a grasp's cost")
    ik: IkParams = param(IkParams(), "the batched IK that checks a grasp's reach (c_kin)")

    def __post_init__(self):
        if self.mode not in MODES:
            raise ParamError(f"{self.mode!r} is not one of {', '.join(MODES)}", "mode")
        for name in ("max_angular_speed", "assist_speed", "user_lookahead_s", "cost_per_m", "moved_m"):
            if getattr(self, name) <= 0:
                raise ParamError(f"must be positive, not {getattr(self, name)}", name)
        if any(low > high for low, high in zip(self.release_area_lower_m, self.release_area_upper_m)):
            raise ParamError(f"{self.release_area_lower_m} is above its upper corner {self.release_area_upper_m}",
                             "release_area_lower_m")
        if self.steady_reports < 1:
            raise ParamError(f"must be at least 1, not {self.steady_reports}", "steady_reports")
        if not 0.0 < self.alpha_min < 1.0:
            raise ParamError(f"must be in (0, 1), not {self.alpha_min}", "alpha_min")

    @property
    def release_area_m(self) -> tuple[Corner, Corner] | None:
        """(lower, upper) corners of the box above the release area, where a plain open signal lets
        the held object go; its floor is the top of a fixture (the platform); None: no such area."""
        area = (self.release_area_lower_m, self.release_area_upper_m)
        return None if area[0] == area[1] else area
