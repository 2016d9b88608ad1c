"""``ait rig chaos``'s measures of a kill, on hand-made samples of the hand."""

import numpy as np
import pytest

from ait.launcher.chaos import fault_kind, path_after_m, speeds, time_to_stop_s

T_US = np.arange(0, 600_000, 2_000, dtype=np.int64)  # 0.6 s of 500 Hz samples


def braking_path() -> np.ndarray:
    """The hand at 10 cm/s along x until 50 ms, braking at 1 m/s^2 to rest at 150 ms, then still."""
    t = T_US / 1e6
    x = np.where(t < 0.05, 0.1 * t, 0.005 + 0.1 * (t - 0.05) - 0.5 * (t - 0.05) ** 2)
    x = np.where(t > 0.15, 0.005 + 0.1 * 0.1 - 0.5 * 0.01, x)
    return np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)


def test_speed_is_taken_over_the_window_before_each_sample():
    v = speeds(T_US, braking_path(), window_us=20_000)
    assert v[0] == 0.0 and v[20] == pytest.approx(0.1), "10 cm/s at 40 ms"
    assert v[50] == pytest.approx(0.1 - 1.0 * (0.1 - 0.05 - 0.01)), "braking: the mean over 80-100 ms, 6 cm/s"
    assert v[-1] == 0.0


def test_the_hand_stops_once_its_speed_stays_below_1_cm_s_for_300_ms():
    v = speeds(T_US, braking_path(), window_us=20_000)
    # braking, the mean speed over the 20 ms before t is 0.1 - (t - 0.01 - 0.05): below 1.1 cm/s from
    # t = 149 ms, first sampled at 150 ms, 100 ms after a kill at 50 ms
    assert time_to_stop_s(T_US, v, kill_us=50_000, stopped=0.011) == pytest.approx(0.100, abs=1e-9)
    assert time_to_stop_s(T_US, v, kill_us=200_000) == 0.0, "still at the kill"
    assert time_to_stop_s(T_US, v, kill_us=400_000) is None, "the samples end before 300 ms of stillness"
    assert time_to_stop_s(T_US, v, kill_us=700_000) is None, "no sample after the kill"


def test_a_hand_moved_again_by_the_restarted_service_has_stopped_all_the_same():
    path = braking_path()
    path[T_US >= 500_000, 0] += 0.1 * (T_US[T_US >= 500_000] - 500_000) / 1e6  # 10 cm/s again from 500 ms
    v = speeds(T_US, path, window_us=20_000)
    assert time_to_stop_s(T_US, v, kill_us=50_000, stopped=0.011) == pytest.approx(0.100, abs=1e-9)
    assert time_to_stop_s(T_US, v, kill_us=300_000) is None, "still for 200 ms only, then moving"


def test_the_path_after_a_kill_is_its_length_over_the_span():
    path = braking_path()
    assert path_after_m(T_US, path, kill_us=50_000, span_s=0.1) == pytest.approx(0.1 * 0.1 - 0.5 * 0.01)
    assert path_after_m(T_US, path, kill_us=160_000, span_s=0.5) == 0.0


def test_a_fault_is_counted_by_its_kind_not_its_figures():
    assert fault_kind("J7 at -2.89 rad/s (limit 2.50)") == "J7 over-speed"
    assert fault_kind("J2 commanded 95.0 N m") == "J2 torque"
    assert fault_kind("no WAM_COMMAND for 51 ms") == "no WAM_COMMAND"
