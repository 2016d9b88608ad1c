import pytest

from ait.runtime.transport import RECV_BUF_BYTES, LcmUnavailable, bus_url, check_bus, open_lcm


def test_udpm_urls_get_a_receive_buffer_large_enough_for_camera_frames(monkeypatch):
    monkeypatch.delenv("LCM_DEFAULT_URL", raising=False)
    assert bus_url() == f"udpm://239.255.76.67:7667?ttl=0&recv_buf_size={RECV_BUF_BYTES}"
    assert bus_url("udpm://239.255.76.67:7700") == f"udpm://239.255.76.67:7700?recv_buf_size={RECV_BUF_BYTES}"
    assert bus_url("udpm://239.255.76.67:7700?recv_buf_size=1024") == "udpm://239.255.76.67:7700?recv_buf_size=1024"
    assert bus_url("memq://") == "memq://"
    monkeypatch.setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7777?ttl=1")
    assert bus_url().startswith("udpm://239.255.76.67:7777?ttl=1&recv_buf_size=")


def test_a_bus_that_cannot_open_says_how_to_fix_it():
    with pytest.raises(LcmUnavailable, match="cannot open LCM at nosuch://"):
        open_lcm("nosuch://")


def test_the_bus_check_sends_itself_a_message():
    assert check_bus("memq://") == []
