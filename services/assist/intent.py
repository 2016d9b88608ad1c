"""Goal inference by maximum entropy (the paper's "User Intent Inference via Maximum Entropy").

p(xi_{S->E} | G) = exp(-c(xi_{S->E}) - c(xi*_{E->G})) / exp(-c(xi*_{S->G})), the first-order
approximation of the partition function (Dragan and Srinivasa 2013), with the Euclidean cost
c = beta x distance; Bayes' rule over the finite goals with a prior gives P(G | xi). The cost of
the trajectory so far is the same for every goal, so the posterior depends on how much closer E
is to G than S was: a goal the hand heads for gains, one it passes by loses.
"""

from collections.abc import Sequence

import numpy as np

from services.assist.vectors import distance


def goal_posterior(start_m: Sequence[float], hand_m: Sequence[float], goals_m: Sequence[Sequence[float]],
                   cost_per_m: float, prior: np.ndarray | None = None) -> np.ndarray:
    """P(G | xi_{S->E}) over the n goal positions (3 each); uniform prior when none is given. The
    distances are plain floats, goal by goal: on 3-vectors numpy's per-call cost was most of the work."""
    so_far = distance(hand_m, start_m)
    log_p = np.array([-cost_per_m * (so_far + distance(goal, hand_m) - distance(goal, start_m)) for goal in goals_m])
    if len(log_p) == 0:
        return log_p
    if prior is not None:
        log_p = log_p + np.log(prior)
    p = np.exp(log_p - log_p.max())  # exp of the largest is 1: no overflow, no underflow of them all
    return p / p.sum()
