"""Depth noise of a structured-light RGB-D sensor (Kinect-like), applied to a perfect depth image.

Such a sensor measures disparity, in 1/8 pixel steps, against a projector ``baseline_m`` away:
depth is quantised in steps that grow with the square of the range, and so does its random error
(Khoshelham and Elberink 2012: about 1.4 mm at 1 m, growing as z^2). Where depth jumps (object
edges), the projector's pattern is shadowed and the sensor returns nothing; a few pixels drop out
at random, and nothing is returned outside the working range.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DepthNoise:
    focal_px: float = 580.0  # of the sensor's native 640 x 480 disparity image
    baseline_m: float = 0.075
    subpixel: float = 1 / 8
    sigma_per_m2: float = 1.4e-3  # random error at 1 m, times z^2
    edge_jump_m: float = 0.03  # a jump larger than this to a neighbour invalidates the pixel
    dropout: float = 0.002  # fraction of pixels lost at random
    min_range_m: float = 0.4
    max_range_m: float = 4.0

    def quantised(self, depth_m: np.ndarray) -> np.ndarray:
        """Depth rounded to the nearest representable disparity."""
        fb = self.focal_px * self.baseline_m
        disparity = fb / depth_m
        disparity /= self.subpixel
        np.round(disparity, out=disparity)
        disparity *= self.subpixel
        return np.divide(fb, disparity, out=disparity)


def noisy_depth(depth_m: np.ndarray, noise: DepthNoise, rng: np.random.Generator) -> np.ndarray:
    """What the sensor reports for a perfect depth image; 0 where it reports nothing."""
    lost = (depth_m < noise.min_range_m) | (depth_m > noise.max_range_m)
    lost |= _edges(depth_m, noise.edge_jump_m)
    lost.flat[_dropouts(lost.size, noise.dropout, rng)] = True
    read = ~lost
    exact_m = depth_m[read]  # noise only where the sensor reads: often a third of the picture is empty
    # in place, in the order of depth + normal * sigma * depth ** 2, in float32: depth to half a
    # micrometre at 4 m, and normals drawn faster than float64's
    depth = rng.standard_normal(size=exact_m.shape, dtype=np.float32)
    depth *= noise.sigma_per_m2
    depth *= np.square(exact_m, dtype=np.float32)
    depth += exact_m
    np.maximum(depth, noise.min_range_m, out=depth)
    reported = np.zeros(depth_m.shape, np.float32)
    reported[read] = noise.quantised(depth)
    return reported


def _dropouts(pixels: int, fraction: float, rng: np.random.Generator) -> np.ndarray:
    """The flat indices of the pixels lost at random, each with probability ``fraction``: how many
    (binomial) and then which (all sets of that many alike), rather than a uniform draw per pixel."""
    return rng.choice(pixels, rng.binomial(pixels, fraction), replace=False)


def _edges(depth_m: np.ndarray, jump_m: float) -> np.ndarray:
    """Pixels with a 4-neighbour more than ``jump_m`` away in depth."""
    edges = np.zeros(depth_m.shape, bool)
    for near, far in (((slice(1, None),), (slice(None, -1),)),  # vertical neighbours
                      ((slice(None), slice(1, None)), (slice(None), slice(None, -1)))):  # horizontal
        jump = np.subtract(depth_m[near], depth_m[far])
        np.abs(jump, out=jump)
        jumps = jump > jump_m
        edges[near] |= jumps
        edges[far] |= jumps
    return edges
