"""Which servo commands the arm: hand-made sequences of (state utime, applied command utime)."""

from services.servo.role import Role

PATIENCE_US = 20_000


def test_a_primary_takes_an_arm_never_commanded_and_a_standby_waits():
    primary, standby = Role(standby=False, patience_us=PATIENCE_US), Role(standby=True, patience_us=PATIENCE_US)
    assert primary.update(1_000, 0) == "takes the arm: the arm was never commanded" and primary.commanding
    assert standby.update(1_000, 0) == "" and not standby.commanding


def test_a_standby_takes_the_arm_once_the_applied_command_is_older_than_its_patience():
    standby = Role(standby=True, patience_us=PATIENCE_US)
    assert standby.update(100_000, 98_000) == "", "a command 2 ms old: the active servo is alive"
    assert standby.update(120_000, 100_000) == "", "20 ms: not yet"
    assert standby.update(122_000, 100_000) == "takes the arm: no command applied for 22 ms"
    standby.sent_command(122_000)
    assert standby.update(124_000, 100_000) == "", "the dead servo's last command is no other servo's"
    assert standby.update(126_000, 122_000) == "" and standby.commanding


def test_a_servo_steps_back_for_another_servos_commands_the_primary_too():
    """The arm takes one servo's commands at a time: another's applied means this one's were refused."""
    standby = Role(standby=True, patience_us=PATIENCE_US)
    standby.update(130_000, 100_000)
    for utime in (130_000, 132_000):
        standby.sent_command(utime)
    assert standby.update(134_000, 133_000) == "steps back: another servo commands the arm"
    assert not standby.commanding
    primary = Role(standby=False, patience_us=PATIENCE_US)
    primary.update(1_000, 0)
    primary.sent_command(1_000)
    assert primary.update(3_000, 1_000) == "" and primary.commanding, "its own command applied"
    assert primary.update(5_000, 4_000) == "steps back: another servo commands the arm"


def test_a_restarted_primary_listens_while_another_servo_commands():
    primary = Role(standby=False, patience_us=PATIENCE_US)
    assert primary.update(200_000, 198_000) == "" and not primary.commanding
