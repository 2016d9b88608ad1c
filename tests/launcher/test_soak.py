"""``ait rig soak``'s figures from what it hears on the bus, against hand-made messages."""

import os

from ait import msgs
from ait.launcher.soak import Observed, percentiles_ms, report, session_cpu_s

WAM = msgs.wam_state_t


def state(utime: int, safety: int = WAM.SAFETY_ACTIVE, reason: str = "") -> bytes:
    msg = WAM()
    msg.utime, msg.safety, msg.safety_reason = utime, safety, reason
    return msg.encode()


def test_faults_are_counted_once_each_by_kind_and_cause():
    seen = Observed()
    over_speed = (WAM.SAFETY_FAULT_VELOCITY, "J7 at -2.60 rad/s (limit 2.50)")
    states = [(WAM.SAFETY_ACTIVE, ""), over_speed, over_speed, (WAM.SAFETY_ACTIVE, ""),
              (WAM.SAFETY_FAULT_TIMEOUT, "no WAM_COMMAND for 51 ms")]
    for i, (safety, reason) in enumerate(states):
        seen.on_message("WAM_STATE", state(i * 2000, safety, reason), i * 2000)
    assert seen.faults == {("velocity", "J7 over speed"): 1, ("watchdog", "no WAM_COMMAND for ms"): 1}


def test_each_fault_is_reported_with_when_and_in_which_trial():
    seen = Observed()
    seen.on_message("WAM_STATE", state(0), 1_000_000)
    for kind, at_us in ((msgs.trial_event_t.EVENT_START, 2_000_000), (msgs.trial_event_t.EVENT_TIMEOUT, 3_000_000)):
        event = msgs.trial_event_t()
        event.object, event.event = "cube_100mm", kind
        seen.on_message("TRIAL_EVENT", event.encode(), at_us)
    seen.on_message("WAM_STATE", state(2, WAM.SAFETY_FAULT_VELOCITY, "J6 at 2.57 rad/s (limit 2.50)"), 3_500_000)
    assert "  2.5 s in, after a trial of cube_100mm (timeout): J6 at 2.57 rad/s (limit 2.50)" in report(
        seen, 1, None, None).splitlines()


def test_the_state_rate_is_counted_per_whole_second_at_the_listener():
    seen = Observed()
    for i in range(1500):  # 500 Hz for 3 s
        seen.on_message("WAM_STATE", state(i * 2000), 1_000_000 + i * 2000)
    assert "WAM_STATE at the logger: 500.0 Hz mean, 1 s windows p50 500 min 500" in report(seen, 0.05, None, None)


def test_trials_are_counted_by_object_and_ending():
    seen = Observed()
    for obj, kind in (("cube_50mm", msgs.trial_event_t.EVENT_SUCCESS), ("cube_50mm", msgs.trial_event_t.EVENT_GRASP),
                      ("ball_75mm", msgs.trial_event_t.EVENT_TIMEOUT)):
        event = msgs.trial_event_t()
        event.object, event.event = obj, kind
        seen.on_message("TRIAL_EVENT", event.encode(), 0)
    assert seen.trials_ended == 2
    assert "trials: ball_75mm 1 timeout; cube_50mm 1 success" in report(seen, 1, None, None)


def test_heartbeats_give_each_services_cpu_share_and_the_emulators_lateness():
    seen = Observed()
    for share, overruns in ((0.3, 2), (0.5, 5)):  # overruns since the emulator started
        beat = msgs.heartbeat_t()
        beat.name, beat.metric_names, beat.metric_values, beat.num_metrics = "emulator", ["cpu_share"], [share], 1
        task = msgs.task_stats_t()
        task.name, task.lateness_p50_s, task.lateness_p99_s, task.lateness_max_s = "step", 1e-5, 4e-4, 2e-3
        task.overruns = overruns
        beat.tasks, beat.num_tasks = [task], 1
        seen.on_message("HEARTBEAT", beat.encode(), 0)
    text = report(seen, 1, 1.25, 0.5)
    assert "emulator 0.40; services 0.40; every process of the rig 1.25" in text
    assert "worst p99 0.40 ms, worst max 2.00 ms; 3 overruns" in text and "log growth: 0.50 MB/s" in text


def test_percentiles_and_session_cpu():
    assert percentiles_ms([1000, 2000, 3000]) == "p50 2.00, p99 2.98, p99.9 3.00, max 3.00 ms (3)"
    assert session_cpu_s(os.getsid(0)) > 0, "this test's own session has used some CPU"


def test_lost_messages_are_reported_by_service_against_its_own_count():
    from ait.tools.losses import Losses

    seen = Observed()
    seen.losses = Losses({"emulator": ("WAM_STATE",)})
    for published in (10, 14):
        beat = msgs.heartbeat_t()
        beat.name, beat.messages_published, beat.pid = "emulator", published, 3
        seen.losses.add("HEARTBEAT", beat.encode())
        seen.losses.add("WAM_STATE", state(0))
    assert "messages lost (each service's count of what it published against the log's): emulator 2 of 4" \
        in report(seen, 1, None, None)


def test_each_applied_torque_is_aged_in_steps_from_the_state_it_was_computed_from():
    seen = Observed()

    def step(k: int, applied_from: int | None) -> None:
        msg = WAM()
        msg.utime, msg.safety = 2000 * k, WAM.SAFETY_ACTIVE
        msg.command_utime = 2000 * applied_from + 500 if applied_from is not None else 0
        seen.on_message("WAM_STATE", msg.encode(), msg.utime)
        command = msgs.wam_command_t()  # the servo's answer to this state, 0.5 ms later
        command.utime, command.state_utime = msg.utime + 500, msg.utime
        seen.on_message("WAM_COMMAND", command.encode(), command.utime)

    for k, applied_from in enumerate([None, 0, 1, 1, 3, 4, 4, 4]):  # late twice: once by 1 step, once by 2
        step(k, applied_from)
    assert dict(seen.torque_ages.steps) == {1: 4, 2: 2, 3: 1}
    assert "1 step 57.14 %, 2 steps 28.57 %, 3 or more 14.29 % (7)" in report(seen, 1, None, None)
