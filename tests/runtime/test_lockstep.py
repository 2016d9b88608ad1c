import hashlib
from dataclasses import dataclass

import pytest

from ait import msgs
from ait.runtime import Lockstep, Periodic, Service, param
from ait.runtime.lockstep import DEFAULT_START_UTIME
from tests.fixtures.services import NoisyFilter, NoisySource, Pinger, Ponger, RateProbe, user_command


def test_periodic_tasks_fire_at_exactly_their_rates_over_ten_seconds():
    with Lockstep() as sim:
        probe = sim.add(RateProbe)
        sim.run_for(10.0)
    fast = [t - DEFAULT_START_UTIME for t in probe.fast_times]
    bins = [t - DEFAULT_START_UTIME for t in probe.bin_times]
    assert fast == list(range(0, 10_000_000, 2000))  # 5000 runs, every 2 ms
    assert bins == list(range(0, 10_000_000, 30000))  # 334 runs, every 30 ms
    assert set(probe.fast_dts) == {0.002}


def test_a_rate_that_is_not_a_whole_number_of_microseconds_is_refused():
    from ait.runtime import Periodic

    with pytest.raises(ValueError, match="not a whole number of microseconds"):
        Periodic("bins", hz=33.0).period_us  # noqa: B018 - the property raises


@dataclass(frozen=True)
class TickerParams:
    rate_hz: float = param(100.0, "ticks per second")


class Ticker(Service):
    """Ticks at the rate its parameters give."""

    name = "ticker"
    Params = TickerParams
    periodic = (Periodic("tick", hz="rate_hz"),)

    def tick(self, now, dt):
        self.ctx.metrics["dt_s"] = dt


def test_a_rate_named_by_a_parameter_is_read_from_the_parameters_and_checked():
    with Lockstep() as sim:
        ticker = sim.add(Ticker, TickerParams(rate_hz=250.0))
        sim.run_for(0.01)
    assert ticker.ctx.metrics["dt_s"] == 0.004
    with pytest.raises(ValueError, match="33.0 Hz is a period of 30303.030 us, not a whole number"):
        Lockstep().add(Ticker, TickerParams(rate_hz=33.0))

    class Misnamed(Ticker):
        """Names a rate parameter it does not have."""

        periodic = (Periodic("tick", hz="rate"),)

    with pytest.raises(ValueError, match="takes its rate from 'rate', which its parameters do not have"):
        Misnamed.check_declarations()


def test_messages_are_delivered_in_publication_order_at_the_time_of_publication():
    seen = []
    with Lockstep() as sim:
        sim.add(Pinger)
        sim.add(Ponger)
        sim.tap("USER_COMMAND|SERVO_TARGET", lambda channel, data, now: seen.append((channel, now)))
        sim.run_for(0.2)
    pings = [now for channel, now in seen if channel == "USER_COMMAND"]
    assert len(pings) == 4  # 20 Hz over 0.2 s
    # each ping is answered at once, before the next ping
    assert seen == [(channel, now) for now in pings for channel in ("USER_COMMAND", "SERVO_TARGET")]


def test_a_killed_service_neither_hears_nor_acts_and_the_others_go_on():
    seen = []
    with Lockstep() as sim:
        pinger = sim.add(Pinger)
        sim.add(Ponger)
        sim.tap("USER_COMMAND|SERVO_TARGET", lambda channel, data, now: seen.append(channel))
        sim.run_for(0.2)
        sim.kill("ponger")  # it hears the pings no more
        sim.run_for(0.2)
        assert (seen.count("USER_COMMAND"), seen.count("SERVO_TARGET"), pinger.ctx.metrics["answers"]) == (8, 4, 4)
        with pytest.raises(KeyError, match="no service 'ponger' in this rig; it has pinger"):
            sim.service("ponger")
        sim.kill("pinger")  # its timer fires no more
        sim.run_for(0.2)
    assert seen.count("USER_COMMAND") == 8


def _log_digest(tmp_path, seed: int, name: str) -> str:
    path = tmp_path / f"{name}.lcmlog"
    with Lockstep(seed=seed, record=path) as sim:
        sim.add(NoisySource)
        sim.add(NoisyFilter)
        sim.run_for(3.0)
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_the_same_seed_gives_the_same_log_and_another_seed_another(tmp_path):
    first = _log_digest(tmp_path, seed=7, name="first")
    again = _log_digest(tmp_path, seed=7, name="again")
    other = _log_digest(tmp_path, seed=8, name="other")
    assert first == again
    assert first != other


def test_heartbeats_report_exact_rates_in_virtual_time():
    beats = []
    with Lockstep() as sim:
        sim.add(NoisyFilter)
        sim.tap("HEARTBEAT", lambda channel, data, now: beats.append(msgs.heartbeat_t.decode(data)))
        sim.run_for(2.5)
    # every second, and one more as the runner closes
    assert [b.utime - DEFAULT_START_UTIME for b in beats] == [0, 1_000_000, 2_000_000, 2_500_000]
    at_two_seconds = beats[2]
    step = at_two_seconds.tasks[0]
    assert (step.name, step.achieved_hz, step.lateness_max_s, step.overruns) == ("step", 500.0, 0.0, 0)
    assert at_two_seconds.pid == 0
    assert at_two_seconds.messages_published == 1001 + 2  # targets at 0, 2 ms .. 2 s; two heartbeats
    assert beats[-1].state == msgs.heartbeat_t.STATE_STOPPING


def test_services_cannot_be_added_after_start():
    with Lockstep() as sim:
        sim.add(Pinger)
        sim.run_for(0.1)
        with pytest.raises(RuntimeError, match="before start"):
            sim.add(Ponger)


def test_a_rig_closed_before_it_ran_lets_an_error_inside_it_through():
    with pytest.raises(ValueError, match="the test's own error"), Lockstep() as sim:
        sim.add(Pinger)
        raise ValueError("the test's own error")


def test_a_service_is_found_by_its_name():
    with Lockstep() as sim:
        pinger = sim.add(Pinger)
        assert sim.service(Pinger.name) is pinger
        with pytest.raises(KeyError, match="no service 'nope' in this rig"):
            sim.service("nope")


def test_run_until_stops_after_the_step_where_the_condition_holds():
    with Lockstep() as sim:
        probe = sim.add(RateProbe)
        sim.run_for(10.0, stop_when=lambda: len(probe.bin_times) == 5)
        assert sim.now == DEFAULT_START_UTIME + 4 * 30000
        sim.run_for(0.031)  # and goes on from there, with the timers still due at that time
        assert len(probe.bin_times) == 6
        assert probe.fast_times[-1] == DEFAULT_START_UTIME + 150_000


def test_messages_published_before_start_reach_services_once_all_have_started():
    with Lockstep() as sim:
        sim.add(Ponger)
        answers = []
        sim.tap("SERVO_TARGET", lambda channel, data, now: answers.append(now))
        sim.publish("USER_COMMAND", user_command(5))
        assert answers == []
        sim.start()
        assert answers == [DEFAULT_START_UTIME]
