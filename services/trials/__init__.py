"""Trials: the experimenter of the paper's ARAT, Box and Blocks and multi-object experiments.

``protocols`` says what each protocol sets up, asks and counts; ``scoring`` judges a trial from the
scene's truth; ``marks`` reads an experimenter's keyboard marks for hardware runs; ``service`` runs
the trials on the bus.
"""

from services.trials.service import Trials

__all__ = ["Trials"]
