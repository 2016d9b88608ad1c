"""The servo drives the emulated WAM (lockstep, real PyBullet): tracking, limits under random
commands, compliance at the table, stalls above the wrist, the deadman, refused targets."""

import numpy as np
import pytest

from ait import msgs
from ait.launcher.chaos import speeds
from ait.model_library import load_object
from ait.runtime import Lockstep
from services.emulator.safety import ACTIVE
from services.emulator.service import EmulatorParams
from services.servo import Servo
from services.servo.params import ServoParams
from services.servo.task_space import rotation_error
from tests.services.servo.conftest import DESCRIPTION, Target, elbow_height, grasp, target

PARAMS = ServoParams()
BOX = np.array(PARAMS.workspace_lower_m), np.array(PARAMS.workspace_upper_m)
PALM_DOWN = (0.7071068, 0.7071068, 0.0, 0.0)


def velocity_target(linear=(0.0, 0.0, 0.0), angular=(0.0, 0.0, 0.0)) -> Target:
    return target(translation=Target.TARGET_VELOCITY, rotation=Target.TARGET_VELOCITY, linear_velocity=linear,
                  angular_velocity=angular)


def speed_over(states, seconds: float) -> np.ndarray:
    steps = round(seconds / 0.002)
    return (grasp(states[-1])[:3, 3] - grasp(states[-1 - steps])[:3, 3]) / seconds


def test_a_constant_velocity_is_followed_with_a_bounded_error_and_no_turn(servo_rig):
    rig = servo_rig()
    rig.drive(lambda t: target(), 0.3)
    start = grasp(rig.last())
    rig.drive(lambda t: target(translation=Target.TARGET_VELOCITY, linear_velocity=(0.05, 0.1, -0.05)), 2.0)
    np.testing.assert_allclose(speed_over(rig.states, 1.0), [0.05, 0.1, -0.05], atol=0.005)
    turned = np.linalg.norm(rotation_error(grasp(rig.last())[:3, :3], start[:3, :3]))
    assert np.degrees(turned) < 1.0, "the held orientation does not drift"


def test_a_pose_is_reached_within_1_cm_and_3_degrees(servo_rig):
    rig = servo_rig()
    goal = np.array([0.65, -0.2, 0.2])
    rig.drive(lambda t: target(translation=Target.TARGET_POSE, rotation=Target.TARGET_POSE, position=goal,
                               orientation=(0.8660254, 0.5, 0.0, 0.0)), 4.0)  # palm down, turned 60 deg
    reached = grasp(rig.last())
    assert np.linalg.norm(reached[:3, 3] - goal) < 0.01
    orientation = np.array([[0.5, 0.8660254, 0.0], [0.8660254, -0.5, 0.0], [0.0, 0.0, -1.0]])
    assert np.degrees(np.linalg.norm(rotation_error(orientation, reached[:3, :3]))) < 3.0


def test_the_wrist_passes_through_j6_zero_without_a_fault(servo_rig):
    rig = servo_rig()
    rig.drive(lambda t: velocity_target(angular=(0.0, -0.4, 0.0)), 3.0)  # pitch the palm: J6 0.64 -> below 0
    j6 = [state.position[5] for state in rig.states]
    assert max(j6) > 0.5 and min(j6) < -0.5
    assert all(state.safety == ACTIVE for state in rig.states[100:])


def random_target(rng: np.random.Generator) -> Target:
    """A new command every 0.5 s: a velocity (translation and rotation), a pose in the box, or a hold."""
    kind = rng.choice(["velocity", "velocity", "pose", "hold"])
    if kind == "velocity":
        return velocity_target(rng.normal(0.0, 0.12, 3), rng.normal(0.0, 0.3, 3))
    if kind == "pose":
        return target(translation=Target.TARGET_POSE, rotation=Target.TARGET_HOLD,
                      position=rng.uniform(*BOX), max_linear_speed=0.3)
    return target()


def test_sixty_seconds_of_random_commands_keep_every_limit(servo_rig):
    rig = servo_rig()
    rng = np.random.default_rng(7)
    for _ in range(120):
        rig.drive(lambda t, command=random_target(rng): command, 0.5)
    states = rig.states[50:]  # from the first command on
    assert all(state.safety == ACTIVE for state in states), rig.last().safety_reason
    q = np.array([state.position for state in states])
    limits = DESCRIPTION.arm.position_limits_rad
    assert np.all(q >= limits[:, 0]) and np.all(q <= limits[:, 1])
    positions = np.array([grasp(state)[:3, 3] for state in states[::5]])
    tolerance = 0.01  # the reference stops on the faces; the arm sags below it by up to ~7 mm (the soft wrist)
    assert np.all(positions >= BOX[0] - tolerance) and np.all(positions <= BOX[1] + tolerance)
    assert min(elbow_height(state) for state in states[::5]) > PARAMS.elbow_margin_m


def test_pushing_the_hand_onto_the_table_is_yielded_to_and_let_go(servo_rig):
    rig = servo_rig(ServoParams(workspace_lower_m=(0.2, -0.7, -0.1)))  # a box that lets the fingers reach the table
    rig.drive(lambda t: target(translation=Target.TARGET_VELOCITY, linear_velocity=(0.0, 0.0, -0.1)), 5.0)
    forces = np.array([np.linalg.norm(ft.force) for ft in rig.rig.received["WAM_FT"]])
    start = 250  # the F/T reads a transient while the arm settles at start-up
    contact = start + int(np.argmax(forces[start:] > 10.0))
    assert contact > start, "the fingers reached the table"
    settled = forces[contact + 50:]  # after the impact (rigid bodies: a one-sample spike)
    assert settled.max() < 30.0, "the push is yielded to"
    rig.drive(lambda t: target(), 1.0)
    assert max(np.linalg.norm(ft.force) for ft in rig.rig.received["WAM_FT"][-250:]) < 6.0, "and let go of"
    assert rig.servo.ctx.metrics["stalled_joints"] == 0, "the F/T saw the contact: no stall"


def test_a_late_target_slows_the_hand_and_the_next_one_restores_its_speed(servo_rig):
    rig = servo_rig()
    moving = target(translation=Target.TARGET_VELOCITY, linear_velocity=(0.0, 0.1, 0.0))
    rig.drive(lambda t: moving, 1.5)
    full = np.abs(rig.servo.qd_command).max()
    rig.sim.run_for(0.06)  # a target 80 ms old: followed at (100 - 80) / (100 - 45) of its speed
    slowed = np.abs(rig.servo.qd_command).max()
    assert rig.servo.ctx.metrics["stopped"] == 0.0 and 0.3 * full < slowed < 0.8 * full
    rig.drive(lambda t: moving, 1.0)
    np.testing.assert_allclose(speed_over(rig.states, 0.5), [0.0, 0.1, 0.0], atol=0.005)
    assert rig.servo.ctx.metrics["deadman_stops"] == 0


def spawn_block(rig, position) -> msgs.sim_event_t:
    request = msgs.sim_control_t()
    request.op, request.request_id, request.name, request.type = request.OP_SPAWN, 1, "block", "release_platform"
    request.position, request.orientation = list(position), [0.0, 0.0, 0.0, 1.0]
    rig.sim.publish("SIM_CONTROL", request)
    rig.sim.run_for(0.01)
    return rig.last("SIM_EVENT")


def test_the_forearm_against_an_obstacle_stalls_ramps_down_and_recovers(servo_rig):
    rig = servo_rig()
    rig.drive(lambda t: target(), 0.2)
    assert spawn_block(rig, (0.38, 0.2, 0.72)).accepted  # in the air beside the forearm, clear of the hand
    rig.drive(lambda t: target(translation=Target.TARGET_VELOCITY, linear_velocity=(0.0, 0.1, 0.0)), 3.0)
    assert rig.servo.ctx.metrics["stalled_joints"] >= 1
    assert rig.servo.stall.scale[0] == 0.0, "J1, held back by the forearm, lets go"
    assert abs(rig.last("WAM_COMMAND").torque[0]) < 1.0, "nothing but J1's gravity torque (none) is left"
    rig.drive(lambda t: target(translation=Target.TARGET_VELOCITY, linear_velocity=(0.0, -0.1, 0.0)), 1.0)
    assert rig.servo.ctx.metrics["stalled_joints"] == 0 and rig.servo.stall.scale[0] == 1.0
    assert all(state.safety == ACTIVE for state in rig.states[100:])


def test_the_deadman_brakes_from_the_slowdown_on(servo_rig):
    """A target late by a bin starts the braking, so the reference rests by the later of the timeout
    and the slowdown plus the braking time (not the timeout plus the braking); the hand with it: the
    inertial feedforward keeps the soft wrist from swinging the hand on (without it, 0.4 s more above
    1 cm/s)."""
    rig = servo_rig()
    rig.drive(lambda t: target(translation=Target.TARGET_VELOCITY, linear_velocity=(0.0, 0.15, 0.0)), 1.5)
    last_target = rig.sim.now - 20_000
    braking_s = float(np.max(np.abs(rig.servo.qd_command) / np.array(PARAMS.acceleration_limits_rad_s2)))
    assert braking_s > PARAMS.deadman_timeout_s - PARAMS.deadman_slowdown_s, "the braking, not the ramp, sets the stop"
    stop_by = last_target + (PARAMS.deadman_slowdown_s + braking_s) * 1e6
    rig.sim.run_until(int(stop_by) + 2000)
    assert rig.servo.ctx.metrics["stopped"] == 1.0 and rig.servo.ctx.metrics["deadman_stops"] == 1
    np.testing.assert_array_equal(rig.servo.qd_command, 0.0)
    rig.sim.run_for(0.5)
    times = np.array([state.utime for state in rig.states])
    hand = np.array([grasp(state)[:3, 3] for state in rig.states])
    held = times > stop_by + 20_000  # the arm one sampling window behind its reference
    assert speeds(times, hand)[held].max() < 0.01, "below 1 cm/s as the reference stops, and from then on"
    along_y = hand[times > last_target, 1]
    assert along_y.max() - along_y[-1] < 0.002, "no overshoot to come back from"
    assert stop_by - last_target < 0.3e6
    rig.drive(lambda t: target(translation=Target.TARGET_VELOCITY, linear_velocity=(0.0, -0.1, 0.0)), 1.0)
    assert speed_over(rig.states, 0.5)[1] == pytest.approx(-0.1, abs=0.01), "resumes on the next target"


def test_a_pose_far_outside_the_workspace_is_refused_and_the_last_target_kept(servo_rig):
    rig = servo_rig()
    rig.drive(lambda t: target(), 0.2)
    held = grasp(rig.last())[:3, 3]
    rig.drive(lambda t: target(translation=Target.TARGET_POSE, position=(0.5, 0.0, -0.3)), 0.1)  # into the table
    assert rig.servo.ctx.metrics["targets_refused"] == 5
    rig.sim.run_for(0.5)
    assert np.linalg.norm(grasp(rig.last())[:3, 3] - held) < 0.002


def servo_alone_moving(sim: Lockstep) -> tuple[Servo, msgs.wam_state_t]:
    """A servo without an arm, started on ``sim`` and given a 5 cm/s target, and an active
    WAM_STATE at the neutral pose for the test to stamp and send."""
    servo = sim.add(Servo)
    sim.start()
    sim.publish("SERVO_TARGET", velocity_target(linear=(0.05, 0.0, 0.0)))
    state = msgs.wam_state_t()
    state.position, state.safety = list(DESCRIPTION.arm.neutral_rad), ACTIVE
    return servo, state


def test_the_reference_moves_with_the_arms_sampling_time_not_with_when_its_states_arrive():
    """In real time WAM_STATEs arrive with the bus's and the scheduler's jitter; their stamps are the
    arm's. Integrated over arrival times, the reference ran ahead of the arm and fell back."""
    def reference_after(arrival_gaps_us) -> np.ndarray:
        with Lockstep() as sim:
            servo, state = servo_alone_moving(sim)
            stamp = sim.now
            for gap_us in arrival_gaps_us:
                stamp += 2_000
                state.utime = stamp
                sim.run_until(sim.now + gap_us)
                sim.publish("WAM_STATE", state)
            return servo.q_ref

    regular = reference_after([2_000] * 20)  # within the target's deadman slowdown, which goes by arrivals
    jittered = reference_after([2_000 + (700 if i % 2 else -700) for i in range(20)])
    assert np.abs(regular - np.array(DESCRIPTION.arm.neutral_rad)).max() > 1e-4, "the reference moved"
    np.testing.assert_allclose(jittered, regular, atol=1e-12)


def test_a_target_between_two_states_is_answered_at_once_as_if_it_had_come_before_the_state():
    """The arm applies the newest command at its next step; answered only at the next state, the
    user's command waited up to a period longer."""

    def commands(target_after_state: bool) -> list[msgs.wam_command_t]:
        sent = []
        with Lockstep() as sim:
            sim.add(Servo)
            sim.tap("WAM_COMMAND", lambda _channel, data, _now: sent.append(msgs.wam_command_t.decode(data)))
            sim.start()
            sim.publish("SERVO_TARGET", target())
            state = msgs.wam_state_t()
            state.position, state.safety = list(DESCRIPTION.arm.neutral_rad), ACTIVE
            moving = velocity_target(linear=(0.05, 0.0, 0.0))
            moving.cause_utime = 123
            first = sim.now
            for step in range(16):
                state.utime = first + 2_000 * (step + 1)
                sim.run_until(state.utime)
                if step == 10 and not target_after_state:
                    sim.publish("SERVO_TARGET", moving)
                sim.publish("WAM_STATE", state)
                if step == 10 and target_after_state:
                    sim.run_until(sim.now + 500)
                    sim.publish("SERVO_TARGET", moving)
        return sent

    before, between = commands(False), commands(True)
    assert len(between) == len(before) + 1, "one more command: the step done again"
    again = between[11]
    assert (again.cause_utime, again.state_utime) == (123, between[10].state_utime)
    assert between[10].cause_utime == 0 and again.utime == between[10].utime + 500
    assert before[10].torque != before[9].torque, "the moving target changes the torques"
    for early, late in zip(before[10:], between[11:]):
        assert (early.state_utime, early.torque) == (late.state_utime, late.torque)


def test_a_heavy_cube_is_carried_level_once_its_weight_comes_off_the_table(servo_rig):
    """The 10 cm ARAT cube (0.65 kg): closed on while the table carries it, its 6.4 N comes onto the
    hand in the lift. Payload read only at the closing (none), it sank the arm through the
    compliance until the cube dragged on the table; now it is payload, and the carry stays level."""
    rig = servo_rig(emulator=EmulatorParams(scene="empty", start_pose="neutral"))
    cube = load_object("cube_100mm")
    grasp_pose = next(g for g in cube.grasps if g.name == "top_90")
    centre = np.array([0.5, 0.0, 0.05])
    request = msgs.sim_control_t()
    request.op, request.request_id, request.name, request.type = request.OP_SPAWN, 1, "cube", "cube_100mm"
    request.position, request.orientation = list(centre), [0.0, 0.0, 0.0, 1.0]
    rig.sim.publish("SIM_CONTROL", request)
    rig.sim.run_for(0.01)
    assert rig.last("SIM_EVENT").accepted
    at_grasp = centre + grasp_pose.position_m

    def pose(position, hand_mode):
        msg = target(translation=Target.TARGET_POSE, rotation=Target.TARGET_POSE, position=position,
                     orientation=grasp_pose.orientation, hand_mode=hand_mode)
        preshape = grasp_pose.preshape
        msg.hand_preset = [preshape.f1_rad, preshape.f2_rad, preshape.f3_rad, preshape.spread_rad]
        msg.squeeze = grasp_pose.squeeze
        return msg

    rig.drive(lambda t: pose(at_grasp + [0.0, 0.0, 0.1], Target.HAND_PRESET), 3.0)
    rig.drive(lambda t: pose(at_grasp, Target.HAND_PRESET), 3.0)
    rig.drive(lambda t: pose(at_grasp, Target.HAND_SQUEEZE), 2.0)
    lifted = at_grasp + [0.0, 0.0, 0.15]
    rig.drive(lambda t: pose(lifted, Target.HAND_SQUEEZE), 3.0)
    # its weight, and a little of the lift's acceleration: well within the compliance's deadband
    assert cube.mass_kg * 0.95 < rig.servo.payload.mass_kg < cube.mass_kg * 1.25, "its weight is payload"
    heights = []
    for _ in range(4):  # carried 30 cm across, its height looked at every half second
        rig.drive(lambda t: pose(lifted + [0.0, -0.3, 0.0], Target.HAND_SQUEEZE), 0.5)
        heights.append(grasp(rig.last())[2, 3])
    cube_now = rig.rig.truth("cube")
    assert cube_now.touching_hand and not cube_now.touching_table, "still held"
    np.testing.assert_allclose(heights, lifted[2], atol=0.02, err_msg="carried level")


def test_a_numerical_blow_up_holds_the_arm_and_is_counted_not_sent(servo_rig):
    """A torque that is not finite is never published (validation refuses it, and that cycle sent
    no command): the servo holds the arm up on gravity, starts again from where it is, and counts."""
    rig = servo_rig()
    rig.drive(lambda t: target(), 0.3)
    held = grasp(rig.last())[:3, 3]
    commands = len(rig.rig.received["WAM_COMMAND"])
    rig.servo.q_ref = np.full(7, np.nan)  # as a blow-up of the reference would leave it
    rig.drive(lambda t: target(), 0.3)
    assert rig.servo.ctx.metrics["nonfinite_torques"] == 1
    sent = rig.rig.received["WAM_COMMAND"][commands:]
    assert len(sent) >= 0.3 / 0.002 - 2, "a command for every state, the one that blew up too"
    assert all(np.isfinite(c.torque).all() for c in sent)
    assert all(state.safety == ACTIVE for state in rig.states[-150:])
    assert np.linalg.norm(grasp(rig.last())[:3, 3] - held) < 0.005


def test_a_state_stamped_far_from_the_last_moves_the_reference_by_one_period():
    """A spoofed or replayed WAM_STATE stamp (here 1000 s ahead) must not move the reference by what
    its velocity command would do in that gap."""
    with Lockstep() as sim:
        servo, state = servo_alone_moving(sim)
        for stamp_s in (0.002, 0.004, 1000.0, 0.006):
            state.utime = round(stamp_s * 1e6)
            before = servo.q_ref
            sim.run_for(0.002)
            sim.publish("WAM_STATE", state)
            if before is not None:
                assert np.abs(servo.q_ref - before).max() < 0.05 * 0.002 * 10, "one period's worth at most"
        assert servo.ctx.metrics["state_gaps"] == 2, "the jump ahead and the one back"


def _commands_lost_for(rig, seconds: float) -> None:
    """The servo's WAM_COMMANDs go nowhere for ``seconds`` (a servo stalled or restarting), then
    reach the arm again."""
    publish = rig.servo.ctx.publish
    rig.servo.ctx.publish = lambda channel, msg: None if channel == "WAM_COMMAND" else publish(channel, msg)
    rig.drive(lambda t: target(), seconds)
    rig.servo.ctx.publish = publish


def operator_reset() -> msgs.operator_command_t:
    request = msgs.operator_command_t()
    request.op, request.operator_name = msgs.operator_command_t.OP_RESET_FAULT, "tester@rig"
    return request


@pytest.mark.parametrize("clear", [True, False])
def test_a_watchdog_fault_is_cleared_by_the_servo_where_the_policy_allows_else_by_the_operator(servo_rig, clear):
    rig = servo_rig(ServoParams(clear_watchdog_faults=clear))
    rig.drive(lambda t: target(), 0.3)
    _commands_lost_for(rig, 0.08)
    assert rig.last().safety == msgs.wam_state_t.SAFETY_FAULT_TIMEOUT
    sagged = grasp(rig.last())[:3, 3]
    if not clear:
        rig.drive(lambda t: target(), 0.5)
        assert rig.last().safety == msgs.wam_state_t.SAFETY_FAULT_TIMEOUT, "left to the operator"
        sagged = grasp(rig.last())[:3, 3]
        rig.sim.publish("OPERATOR", operator_reset())
    rig.drive(lambda t: target(), 0.5)
    metrics = rig.servo.ctx.metrics
    assert rig.last().safety == ACTIVE
    assert (metrics["watchdog_faults_cleared"], metrics["operator_resets"]) == ((1, 0) if clear else (0, 1))
    assert np.linalg.norm(grasp(rig.last())[:3, 3] - sagged) < 0.01, "taken back where it sagged to (3 mm here)"
    torques = np.array([c.torque for c in rig.rig.received["WAM_COMMAND"][-240:]])
    assert np.abs(np.diff(torques, axis=0)).max() < 2.0, "bumpless: no jump in the commanded torques"


def test_an_operator_reset_of_an_arm_that_is_not_faulted_does_nothing(servo_rig):
    rig = servo_rig(ServoParams())
    rig.drive(lambda t: target(), 0.2)
    rig.sim.publish("OPERATOR", operator_reset())
    rig.drive(lambda t: target(), 0.2)
    assert not any(c.reset_fault for c in rig.rig.received["WAM_COMMAND"])
    assert rig.servo.ctx.metrics["operator_resets"] == 0 and rig.last().safety == ACTIVE
