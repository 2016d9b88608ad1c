import pytest

from ait.runtime.transport import RECV_BUF_BYTES, LcmUnavailable, bus_url, check_bus, open_lcm


def test_udpm_urls_get_a_receive_buffer_large_enough_for_camera_frames(monkeypatch):
    monkeypatch.delenv("LCM_DEFAULT_URL", raising=False)
    monkeypatch.delenv("AIT_RIG_ID", raising=False)
    assert bus_url() == f"udpm://239.255.76.67:7667?ttl=0&recv_buf_size={RECV_BUF_BYTES}"
    assert bus_url("udpm://239.255.76.67:7700") == f"udpm://239.255.76.67:7700?recv_buf_size={RECV_BUF_BYTES}"
    assert bus_url("udpm://239.255.76.67:7700?recv_buf_size=1024") == "udpm://239.255.76.67:7700?recv_buf_size=1024"
    assert bus_url("memq://") == "memq://"
    monkeypatch.setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7777?ttl=1")
    assert bus_url().startswith("udpm://239.255.76.67:7777?ttl=1&recv_buf_size=")


def test_each_rig_id_has_a_bus_of_its_own_unless_a_url_is_named(monkeypatch):
    monkeypatch.delenv("LCM_DEFAULT_URL", raising=False)
    monkeypatch.setenv("AIT_RIG_ID", "3")
    assert bus_url().startswith("udpm://239.255.76.67:7670?ttl=0&")
    monkeypatch.setenv("LCM_DEFAULT_URL", "")  # what compose.yaml gives when it is not set
    assert bus_url().startswith("udpm://239.255.76.67:7670?ttl=0&")
    monkeypatch.setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7777?ttl=1")
    assert bus_url().startswith("udpm://239.255.76.67:7777?ttl=1&")
    monkeypatch.setenv("AIT_RIG_ID", " ")
    monkeypatch.delenv("LCM_DEFAULT_URL")
    assert bus_url().startswith("udpm://239.255.76.67:7667?ttl=0&"), "blank: rig 0"


@pytest.mark.parametrize("bad", ["-1", "one", "1.5", "1000", "²"])
def test_a_bad_rig_id_is_refused_with_what_is_expected(monkeypatch, bad):
    monkeypatch.delenv("LCM_DEFAULT_URL", raising=False)
    monkeypatch.setenv("AIT_RIG_ID", bad)
    with pytest.raises(LcmUnavailable, match=r"AIT_RIG_ID=.*: expected a whole number from 0 to 999"):
        bus_url()


def test_a_bus_that_cannot_open_says_how_to_fix_it():
    with pytest.raises(LcmUnavailable, match="cannot open LCM at nosuch://"):
        open_lcm("nosuch://")


def test_the_bus_check_sends_itself_a_message():
    assert check_bus("memq://") == []
