"""The BCI decoder: one USER_COMMAND per bin of NEURAL_BINS, from a calibrated OLE or Kalman file.

The decoder file is loaded at start against ``expected_channels``, the rig's array configuration,
so that a missing, unreadable or mismatched file stops the service before the first bin instead of
at it. The bins are then checked against the loaded decoder: a bin it cannot decode (another
channel count) is skipped and counted, and while bins are refused the heartbeat says DEGRADED with
the reason, logged once per change. Commands are clipped to the contract's bounds, so that
downstream never drops them. Lost bins (a jump in ``bin_index``) are counted in the heartbeat's
``bins_lost`` and the first loss is logged; decoding goes on with the bins that came (the
smoothing window then reaches a little further back). An index that goes back is a restarted bin
source, not a loss.
"""

from dataclasses import dataclass

import numpy as np

from ait import msgs
from ait.bci.decoder import BadBin
from ait.bci.kalman import KalmanDecoder
from ait.bci.ole import OleDecoder
from ait.runtime import Input, ParamError, Service, Trouble, param
from ait.validation import MAX_USER_SPEED_M_S

KINDS = {cls.kind: cls for cls in (OleDecoder, KalmanDecoder)}
# a hair inside the contract's bound, so that rounding in the scaling never takes a command over it
SPEED_LIMIT_M_S = MAX_USER_SPEED_M_S * (1 - 1e-9)


@dataclass(frozen=True)
class DecoderParams:
    decoder_path: str = param("", "decoder file written by calibration (scripts/make_decoder.py); required")
    kind: str = param("ole", f"the kind of decoder the file holds: {', '.join(KINDS)}")
    expected_channels: int = param(192, "channels per bin: 192 (2 arrays, subject 1) or 384 (4 arrays, subject 2)")

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ParamError(f"{self.kind!r} is not one of {', '.join(KINDS)}", "kind")


class Decoder(Service):
    """Decodes NEURAL_BINS into USER_COMMAND with a calibrated OLE or Kalman decoder."""

    name = "decoder"
    Params = DecoderParams
    inputs = (Input("NEURAL_BINS", "on_bins"),)
    outputs = ("USER_COMMAND",)
    realtime_priority = 50  # the user's commands: below the arm's loops and the logger, above vision

    def start(self, now: int) -> None:
        p = self.params
        if not p.decoder_path:
            raise ParamError("is empty; give the file that calibration wrote (--set decoder_path=PATH, "
                             "see scripts/make_decoder.py)", "decoder.decoder_path")
        self.decoder = KINDS[p.kind].load(p.decoder_path, p.expected_channels)
        self.refusing = Trouble(self.ctx, "decoder", "refusing bins", "decoding bins again")
        self.last_bin_index = None
        self.ctx.metrics.update(bins_decoded=0, bins_refused=0, bins_lost=0, decode_ms=0.0)
        self.ctx.log.info("decoder: %s decoder for %d channels from %s", p.kind, p.expected_channels,
                          p.decoder_path)

    def on_bins(self, msg: msgs.neural_bins_t, now: int) -> None:
        self._count_lost(msg.bin_index)
        clock = self.ctx.perf_counter
        started = clock()
        try:
            decoded = self.decoder.decode(np.frombuffer(msg.counts, dtype="<i2"))
        except BadBin as error:
            self.ctx.metrics["bins_refused"] += 1
            return self.refusing.report(str(error))
        self.ctx.metrics["decode_ms"] = 1e3 * (clock() - started)
        self.ctx.metrics["bins_decoded"] += 1
        self.refusing.report("")
        self.ctx.publish("USER_COMMAND", command(msg.utime, decoded))

    def _count_lost(self, bin_index: int) -> None:
        lost = bin_index - self.last_bin_index - 1 if self.last_bin_index is not None else 0
        self.last_bin_index = bin_index
        if lost <= 0:
            return
        if not self.ctx.metrics["bins_lost"]:
            self.ctx.log.warning("decoder: %d bins lost before bin %d; further losses are counted in "
                                 "the heartbeat's bins_lost, not logged", lost, bin_index)
        self.ctx.metrics["bins_lost"] += lost


def command(bin_utime: int, decoded: np.ndarray) -> msgs.user_command_t:
    """USER_COMMAND for one decoded bin (vx, vy, vz m/s, grasp), within the contract's bounds;
    its utime is the bin's, the cause of everything the command moves."""
    velocity_m_s = decoded[:3]
    speed_m_s = float(np.linalg.norm(velocity_m_s))
    if speed_m_s > SPEED_LIMIT_M_S:
        velocity_m_s = velocity_m_s * (SPEED_LIMIT_M_S / speed_m_s)
    msg = msgs.user_command_t()
    msg.utime = bin_utime
    msg.velocity = tuple(float(v) for v in velocity_m_s)
    msg.grasp_velocity = float(np.clip(decoded[3], -1.0, 1.0))
    msg.source = "decoder"
    return msg
