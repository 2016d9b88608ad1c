"""``ait rig reset``: an operator clears the arm's safety fault, as the WAM's pendant would.

A watchdog fault the servo may clear itself (``clear_watchdog_faults``, the simulated rig's
policy); an over-speed or torque fault says something went wrong that a person should look at, so
only an operator clears it. The request goes to the servo (OPERATOR), which sends ``reset_fault``
and takes the arm up from where it is; this command waits until the arm says it is back.
"""

import getpass
import socket
import sys
import time

from ait import msgs
from ait.contract import ARM_FAULTS, channel
from ait.runtime.transport import LcmUnavailable, bus_url, open_lcm
from ait.validation import MAX_OPERATOR_NAME_CHARS

WAM = msgs.wam_state_t
SAFETY_NAMES = {getattr(WAM, name): name.removeprefix("SAFETY_").lower().replace("_", " ")
                for name in dir(WAM) if name.startswith("SAFETY_")}
ASK_EVERY_S = 0.5  # the request again while the arm stays faulted (a servo restarting missed it)


def add_reset_parser(commands) -> None:
    reset = commands.add_parser("reset", help="clear the arm's safety fault (over-speed, torque, watchdog) "
                                              "through the servo, and wait until the arm is back")
    reset.add_argument("--timeout-s", type=float, default=5.0, help="s to wait for the arm (default 5)")
    reset.add_argument("--url", help="LCM URL (default: $LCM_DEFAULT_URL, else the rig's)")
    reset.set_defaults(func=reset_command)


def reset_command(args) -> int:
    try:
        ok, said = reset_arm(args.url, args.timeout_s, operator_name())
    except LcmUnavailable as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(said, file=sys.stdout if ok else sys.stderr)
    return 0 if ok else 1


def operator_name() -> str:
    return f"{getpass.getuser()}@{socket.gethostname()}"[:MAX_OPERATOR_NAME_CHARS]


def reset_arm(url: str | None, timeout_s: float, operator: str) -> tuple[bool, str]:
    """(whether the arm is unfaulted at the end, what happened)."""
    lc = open_lcm(url)
    states: list[msgs.wam_state_t] = []
    subscription = lc.subscribe("ARM_STATE", lambda _channel, data: states.append(WAM.decode(data)))
    request = msgs.operator_command_t()
    request.op, request.operator_name = msgs.operator_command_t.OP_RESET_FAULT, operator
    deadline = time.monotonic() + timeout_s
    fault = ""
    asked_at = None
    try:
        while time.monotonic() < deadline:
            lc.handle_timeout(50)
            if not states:
                continue
            state = states[-1]
            if state.safety not in ARM_FAULTS:
                return True, (f"the arm is back ({SAFETY_NAMES[state.safety]}); it was faulted: {fault}" if fault
                              else f"the arm is not faulted ({SAFETY_NAMES[state.safety]}): nothing to reset")
            fault = state.safety_reason
            if asked_at is None or time.monotonic() - asked_at >= ASK_EVERY_S:
                request.utime, asked_at = round(time.time() * 1e6), time.monotonic()
                lc.publish(channel("OPERATOR").name, request.encode())
    finally:
        lc.unsubscribe(subscription)
    if not states:
        return False, f"no ARM_STATE within {timeout_s:g} s on {bus_url(url)}: is the rig running, on this URL?"
    return False, f"the arm is still faulted after {timeout_s:g} s ({fault}): is the servo running?"
