from ait import msgs
from ait.runtime import Lockstep
from services.monitor import Monitor
from services.monitor.health import Beat, problems
from services.monitor.service import MonitorParams
from tests.fixtures.services import Pinger

RUNNING, DEGRADED, STOPPING = (msgs.heartbeat_t.STATE_RUNNING, msgs.heartbeat_t.STATE_DEGRADED,
                               msgs.heartbeat_t.STATE_STOPPING)


def test_problems_are_silence_degradation_and_stops():
    now = 10_000_000
    beats = {
        "servo": Beat(now - 500_000, RUNNING, ""),
        "camera": Beat(now - 4_000_000, RUNNING, ""),
        "perception": Beat(now, DEGRADED, "bad frames"),
        "decoder": Beat(now, STOPPING, ""),
    }
    assert problems(beats, now, silence_timeout_s=3.0) == {
        "camera": "silent for 4.0 s",
        "decoder": "stopped",
        "perception": "degraded: bad frames",
    }


def _monitor_state(sim: Lockstep) -> list[tuple[int, str]]:
    """The (state, detail) of each of the monitor's own heartbeats, as they come."""
    states = []

    def on_heartbeat(channel, data, now):
        beat = msgs.heartbeat_t.decode(data)
        if beat.name == "monitor":
            states.append((beat.state, beat.detail))

    sim.tap("HEARTBEAT", on_heartbeat)
    return states


def test_the_monitor_reports_a_missing_service_then_the_rig_as_whole(caplog):
    with Lockstep() as sim:
        sim.add(Monitor, MonitorParams(expected=("pinger", "servo")))
        sim.add(Pinger)
        states = _monitor_state(sim)
        sim.run_for(2.5)
    # at t = 0 the monitor has heard nobody yet; from then on only the servo is missing
    assert states[1] == (DEGRADED, "servo never heard from")
    assert any("servo never heard from" in r.getMessage() for r in caplog.records)


def test_a_service_that_falls_silent_is_reported():
    with Lockstep() as sim:
        sim.add(Monitor, MonitorParams(silence_timeout_s=1.5))
        states = _monitor_state(sim)
        sim.start()
        beat = msgs.heartbeat_t()
        beat.name, beat.state = "servo", RUNNING
        sim.publish("HEARTBEAT", beat)
        sim.run_for(3.5)
    assert states[1] == (RUNNING, "")  # heard 1 s ago
    assert states[2][0] == DEGRADED and states[2][1].startswith("servo silent for 2.0 s")


def test_the_rigs_cpu_share_adds_up_what_the_services_that_are_heard_report():
    with Lockstep() as sim:
        monitor = sim.add(Monitor, MonitorParams(silence_timeout_s=1.5))
        sim.start()
        for name, share in (("servo", 0.25), ("camera", 0.125)):
            beat = msgs.heartbeat_t()
            beat.name, beat.state = name, RUNNING
            beat.metric_names, beat.metric_values, beat.num_metrics = ["cpu_share"], [share], 1
            sim.publish("HEARTBEAT", beat)
        sim.run_for(1.0)
        assert monitor.ctx.metrics["rig_cpu_share"] == 0.375
        sim.run_for(2.0)
        assert monitor.ctx.metrics["rig_cpu_share"] == 0.0, "silent services count for nothing"


def test_heartbeats_under_names_not_in_the_registry_are_refused_and_reported_while_they_come():
    with Lockstep() as sim:
        monitor = sim.add(Monitor, MonitorParams(silence_timeout_s=1.5))
        states = _monitor_state(sim)
        sim.start()
        for name in ("intruder", "servo", "rate_probe"):  # ("../../etc/passwd" is no name: validation refuses it)
            beat = msgs.heartbeat_t()
            beat.name, beat.state = name, RUNNING
            sim.publish("HEARTBEAT", beat)
        sim.run_for(1.0)
        assert set(monitor.beats) == {"servo"}, "only the registered name is a service of the rig"
        assert monitor.ctx.metrics["heartbeats_refused"] == 2
        assert states[-1] == (DEGRADED, "unregistered names 2 heartbeat(s) refused, the first from 'intruder'")
        sim.run_for(2.0)
        assert states[-1] == (DEGRADED, "servo silent for 2.0 s"), "the refusals are forgotten once they stop"
