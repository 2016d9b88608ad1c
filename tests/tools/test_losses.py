"""Lost messages: a service's own count of what it published against what a log holds from it."""

from ait import msgs
from ait.tools.losses import Losses


def heartbeat(name: str, published: int, pid: int = 7) -> bytes:
    beat = msgs.heartbeat_t()
    beat.name, beat.messages_published, beat.pid = name, published, pid
    return beat.encode()


def test_what_a_publisher_counted_and_the_log_does_not_hold_is_lost():
    losses = Losses({"emulator": ("WAM_STATE", "WAM_FT"), "servo": ("WAM_COMMAND",)})
    losses.add("WAM_STATE", b"")  # before the emulator's first heartbeat: not counted
    losses.add("HEARTBEAT", heartbeat("emulator", 100))
    for _ in range(10):
        losses.add("WAM_STATE", b"")
    for _ in range(5):
        losses.add("WAM_FT", b"")
    losses.add("HEARTBEAT", heartbeat("emulator", 100 + 1 + 10 + 7))  # 2 of its 7 WAM_FTs never arrived
    losses.add("WAM_STATE", b"")  # after the last heartbeat: not yet counted by it
    assert losses.figures() == {"emulator": (18, 16)}, "the servo was heard only once"


def test_a_restarted_service_adds_its_lives():
    losses = Losses({"decoder": ("USER_COMMAND",)})
    losses.add("HEARTBEAT", heartbeat("decoder", 50, pid=1))
    losses.add("USER_COMMAND", b"")
    losses.add("HEARTBEAT", heartbeat("decoder", 52, pid=1))  # all of it
    losses.add("HEARTBEAT", heartbeat("decoder", 0, pid=2))
    losses.add("HEARTBEAT", heartbeat("decoder", 3, pid=2))  # a USER_COMMAND lost in between
    assert losses.figures() == {"decoder": (2 + 3, 2 + 1)}


def test_a_channel_two_running_services_publish_is_left_out_with_both():
    losses = Losses({"decoder": ("USER_COMMAND",), "teleop": ("USER_COMMAND",), "servo": ("WAM_COMMAND",)})
    assert losses.uncounted == ["decoder", "teleop"]
    losses.add("HEARTBEAT", heartbeat("decoder", 1))
    losses.add("HEARTBEAT", heartbeat("decoder", 5))
    assert losses.figures() == {}
