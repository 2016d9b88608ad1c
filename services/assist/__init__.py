"""Assist: the user's 4-D command to the servo's target, once per USER_COMMAND.

Direct control passes the user's velocities on (:mod:`ait.direct_control`, shared with the
calibration experimenter). Autonomy infused teleoperation (``autonomy``) joins ``intent`` (the goal
posterior), ``envelopes`` (capture envelopes and grasp costs), ``clearance`` (fingers clear of
fixtures), ``arbitration`` (alpha, the blend, break-away) and ``hand_assist``; ``steady`` averages
a still object's reports; ``params`` declares every parameter once; ``service`` joins them on the bus.
"""

from services.assist.service import Assist

__all__ = ["Assist"]
