import numpy as np
import pytest

from ait.bci.calibration import ortho_impedance, report, simulate_calibration
from ait.bci.population import SUBJECT_1, SUBJECT_2


def test_ortho_impedance_by_hand():
    decoded = np.array([[1.0, 1.0, 0.0, 0.5], [1.0, 2.0, 0.0, 0.0]])
    ideal = np.array([[2.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    # row 0: along x kept, the rest times 0.3; row 1: no ideal direction, all of it is off-target
    np.testing.assert_allclose(ortho_impedance(decoded, ideal, 0.7), [[1.0, 0.3, 0.0, 0.15], [0.3, 0.6, 0.0, 0.0]])
    np.testing.assert_allclose(ortho_impedance(decoded, ideal, 0.0), decoded)


def test_report_by_hand():
    intended = np.column_stack([np.sin(np.linspace(0, 6, 100) + k) for k in range(4)])
    perfect = report(intended, intended)
    np.testing.assert_allclose(perfect.correlation, 1.0)
    np.testing.assert_allclose(perfect.r_squared, 1.0)
    doubled = report(2 * intended, intended)  # r ignores gain, R^2 does not
    np.testing.assert_allclose(doubled.correlation, 1.0)
    sst = np.sum((intended - intended.mean(0)) ** 2, axis=0)
    np.testing.assert_allclose(doubled.r_squared, 1 - np.sum(intended**2, axis=0) / sst)


# Realistic bands for per-axis r of decoded vs intended (ideal) velocity on held-out data after
# step 2: offline calibrations of 2-4 Utah arrays with an OLE report r of about 0.4-0.8
# (Collinger 2013, Wodlinger 2015). In this simulation the ceiling is about 0.75, set by the
# 220 ms lag of the boxcar and the subject's own aiming noise; the 2.5-year-old implant with a third
# of the channels dead and shallower tuning may land lower (its fit and its closed loop are noisier).
BANDS = {SUBJECT_1.name: (0.2, 0.75), SUBJECT_2.name: (0.35, 0.85)}


@pytest.fixture(scope="module")
def results():
    return {p.name: simulate_calibration(p, np.random.default_rng(0)) for p in (SUBJECT_1, SUBJECT_2)}


@pytest.mark.parametrize("name", BANDS)
def test_step2_correlation_in_the_realistic_band_and_at_least_step1(results, name):
    low, high = BANDS[name]
    result = results[name]
    assert np.all((low <= result.step2.correlation) & (result.step2.correlation <= high)), result.step2.correlation
    assert result.step2.mean_correlation >= result.step1.mean_correlation
    assert np.mean(result.step2.r_squared) > 0  # the fitted speed gains keep the commands' scale

