"""Which servo commands the arm, when a standby servo runs beside the active one.

The arm tells every listener which command its motors applied last (WAM_STATE.command_utime), so a
servo needs no other channel to know whether the arm is being commanded: a servo that is not
commanding takes the arm when the applied command has grown older than its patience (the active
servo died or stalled; well within the arm's 50 ms watchdog), and a primary (not ``standby``) also
takes an arm that was never commanded (the rig's start). The arm takes its commands from one servo
at a time (the contract's one publisher per stream), so a servo that finds another's commands
applied while it commands has had its own refused, and steps back: a primary that stalled and came
back, or a restarted one, never fights the standby that took over, and of two that took the arm at
once the one whose commands the arm took goes on.
"""

from collections import deque
from dataclasses import dataclass, field

SENT_KEPT = 64  # own commands remembered, to tell them from another servo's (tens of ms of them)


@dataclass
class Role:
    standby: bool
    patience_us: int
    commanding: bool = False
    sent: deque = field(default_factory=lambda: deque(maxlen=SENT_KEPT))

    def update(self, state_utime: int, command_utime: int) -> str:
        """What this state changes: a reason when the servo takes the arm or steps back, else ""."""
        if not self.commanding:
            if command_utime == 0:
                reason = "" if self.standby else "the arm was never commanded"
            else:
                age_us = state_utime - command_utime
                reason = f"no command applied for {age_us / 1e3:.0f} ms" if age_us > self.patience_us else ""
            self.commanding = bool(reason)
            self.sent.clear()
            return f"takes the arm: {reason}" if reason else ""
        if self.sent and command_utime > self.sent[0] and command_utime not in self.sent:
            self.commanding = False
            return "steps back: another servo commands the arm"
        return ""

    def sent_command(self, utime: int) -> None:
        self.sent.append(utime)
