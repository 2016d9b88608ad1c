"""The quick calibration (about a second): the two-step calibration against a cursor
(``ait.bci.calibration.simulate_calibration``) with a simulated subject's implant, without the rig.

``scripts/make_decoder.py`` runs it, and so does the launcher for a simulated rig whose decoder file
is not there yet (a fresh clone): the rig's subject is simulated, so a decoder calibrated on its
profile is the one a lab would have made first. ``ait calibrate`` runs the same two steps on the rig.
"""

from pathlib import Path

import numpy as np
import yaml

from ait.bci.calibration import simulate_calibration
from ait.bci.population import SubjectProfile
from ait.calibration.cli import report_path
from ait.calibration.session import summary


def write_quick_decoder(out: Path, profile: SubjectProfile, seed: int) -> dict:
    """Writes the step-2 decoder to ``out`` and its held-out report beside it; returns the report."""
    result = simulate_calibration(profile, np.random.default_rng(seed))
    out.parent.mkdir(parents=True, exist_ok=True)
    result.step2_decoder.save(out)
    report = {"profile": profile.name, "seed": seed, "kind": result.step2_decoder.kind,
              "channels": profile.n_channels, "step1": summary(result.step1), "step2": summary(result.step2)}
    report_path(out).write_text(yaml.safe_dump(report, sort_keys=False))
    return report
