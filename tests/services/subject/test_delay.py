import pytest

from services.subject.delay import DelayLine


def test_the_view_is_the_sample_in_force_at_the_time_asked():
    line = DelayLine(keep_us=1000)
    assert line.at(0) is None
    for t in (0, 100, 200):
        line.push(t, f"at {t}")
    assert [line.at(t) for t in (-1, 0, 99, 100, 150, 200, 10_000)] == \
        [None, "at 0", "at 0", "at 100", "at 100", "at 200", "at 200"]


def test_old_samples_go_but_the_one_in_force_at_the_horizon_stays():
    line = DelayLine(keep_us=250)
    for t in range(0, 10_001, 100):
        line.push(t, t)
    assert line.at(10_000 - 250) == 9700, "the sample in force 250 us back"
    assert len(line._times) <= 8, "a bounded history, not every sample since the start"


def test_a_sample_out_of_order_is_refused():
    line = DelayLine(keep_us=100)
    line.push(50, "a")
    with pytest.raises(ValueError, match="sample at 40 us is older than the newest, at 50 us"):
        line.push(40, "b")
