"""Goal inference by maximum entropy (the paper's "User Intent Inference via Maximum Entropy").

p(xi_{S->E} | G) = exp(-c(xi_{S->E}) - c(xi*_{E->G})) / exp(-c(xi*_{S->G})), the first-order
approximation of the partition function (Dragan and Srinivasa 2013), with the Euclidean cost
c = beta x distance; Bayes' rule over the finite goals with a prior gives P(G | xi). The cost of
the trajectory so far is the same for every goal, so the posterior depends on how much closer E
is to G than S was: a goal the hand heads for gains, one it passes by loses.
"""

import numpy as np


def goal_posterior(start_m: np.ndarray, hand_m: np.ndarray, goals_m: np.ndarray, cost_per_m: float,
                   prior: np.ndarray | None = None) -> np.ndarray:
    """P(G | xi_{S->E}) over the (n, 3) goal positions; uniform prior when none is given."""
    goals_m = np.asarray(goals_m, dtype=float).reshape(-1, 3)
    if len(goals_m) == 0:
        return np.zeros(0)
    so_far = np.linalg.norm(hand_m - start_m)
    to_go = np.linalg.norm(goals_m - hand_m, axis=1)
    direct = np.linalg.norm(goals_m - start_m, axis=1)
    log_p = -cost_per_m * (so_far + to_go - direct)
    if prior is not None:
        log_p = log_p + np.log(prior)
    log_p -= log_p.max()  # exp of the largest is 1: no overflow, no underflow of them all
    p = np.exp(log_p)
    return p / p.sum()
