"""Rig health from the heartbeats heard so far: which services are lost, degraded or fine."""

from dataclasses import dataclass

from ait import msgs


@dataclass(frozen=True)
class Beat:
    """The last heartbeat heard from one service."""

    utime: int
    state: int
    detail: str
    cpu_share: float = 0.0  # of one core, over the heartbeat's window (real time only)


def problems(beats: dict[str, Beat], now: int, silence_timeout_s: float) -> dict[str, str]:
    """Service name -> what is wrong with it, for every service that is not simply running."""
    found = {}
    for name, beat in sorted(beats.items()):
        silent_s = (now - beat.utime) / 1e6
        if silent_s > silence_timeout_s:
            found[name] = f"silent for {silent_s:.1f} s"
        elif beat.state == msgs.heartbeat_t.STATE_DEGRADED:
            found[name] = f"degraded: {beat.detail}"
        elif beat.state == msgs.heartbeat_t.STATE_STOPPING:
            found[name] = "stopped"
    return found
