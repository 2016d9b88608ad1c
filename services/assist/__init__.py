"""Assist: the user's 4-D command to the servo's target, once per USER_COMMAND.

So far direct control (``direct``): the user's velocities go to the servo, the computer holds the
wrist orientation. Autonomy infused teleoperation (capture envelopes, intent inference,
arbitration, hand assistance) builds on the same service.
"""

from services.assist.service import Assist

__all__ = ["Assist"]
