"""The paper's multi-object setting: two 7.5 cm blocks 10 to 31 cm apart and a noisy straight-line
user toward one of them. The intended block must lead the posterior before the hand is halfway there
in at least 95 of 100 seeded runs. The hand moves as the user commands (direct control), so what is
scored is the inference alone."""

import numpy as np

from ait.bci.intention import IntentionNoise
from tests.services.assist.test_autonomy import NEUTRAL, autonomy, cube, hand_at

DT = 0.03
SPEED_M_S = 0.1
START = hand_at((0.52, 0.0, 0.40))[:3, 3]


def intended_leads_at_halfway(seed: int) -> bool:
    rng = np.random.default_rng(seed)
    separation = rng.uniform(0.10, 0.31)
    x = rng.uniform(0.45, 0.65)
    blocks = [cube(0, x, separation / 2), cube(1, x, -separation / 2)]
    intended = int(rng.integers(2))
    target = blocks[intended].position_m + [0.0, 0.0, 0.1]  # above it, where a top grasp starts
    noise = IntentionNoise(std=0.25, time_constant_s=0.5, bin_s=DT, rng=rng)  # the calibration's user
    assist, hand = autonomy(), START.copy()
    halfway = np.linalg.norm(target - hand) / 2
    while np.linalg.norm(target - hand) > halfway:
        heading = (target - hand) / np.linalg.norm(target - hand)
        velocity = SPEED_M_S * heading + noise.next()[:3]
        decision = assist.decide(hand_at(hand), NEUTRAL, velocity, 0.0, blocks, False, True, DT)
        hand = hand + velocity * DT
    return int(np.argmax(decision.goal_probabilities)) == intended


def test_the_intended_block_leads_before_halfway_in_95_of_100_runs():
    leads = [intended_leads_at_halfway(seed) for seed in range(100)]
    assert sum(leads) >= 95, f"{sum(leads)} of 100"
