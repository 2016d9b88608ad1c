#!/usr/bin/env python3
"""Calibrates a decoder on a simulated subject's cursor model and writes it for the decoder service.

The quick path (about a second): the two-step calibration against a cursor
(``ait.bci.calibration.simulate_calibration``), with the subject profile's implant but without the
rig; ``scripts/rig`` and the tests use it. ``ait calibrate`` runs the same two steps on the rig in
lockstep (emulator, servo, the subject and decoder services; a few minutes) and writes the same
files. Both write the step-2 OLE decoder to OUT and its held-out report beside it (OUT with the
suffix ``.report.yaml``): per-axis r and R^2 of both steps. Run the decoder with
``ait run decoder --set decoder_path=OUT --set expected_channels=N`` (N: the profile's channels).

Usage: python scripts/make_decoder.py OUT [--profile subject_1] [--seed 0]
"""

import argparse
from pathlib import Path

import yaml

from ait.bci.population import PROFILES
from ait.calibration.cli import report_path
from ait.calibration.quick import write_quick_decoder


def main() -> None:
    profiles = {profile.name: profile for profile in PROFILES}
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="decoder file to write (.npz)")
    parser.add_argument("--profile", choices=profiles, default="subject_1")
    parser.add_argument("--seed", type=int, default=0, help="the calibration session")
    args = parser.parse_args()

    report = write_quick_decoder(args.out, profiles[args.profile], args.seed)
    print(yaml.safe_dump(report, sort_keys=False), end="")
    print(f"decoder in {args.out}, report in {report_path(args.out)}")


if __name__ == "__main__":
    main()
