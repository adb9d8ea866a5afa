"""robowalk_pin._stats against NumPy's median and percentile (the values they replace)."""

from __future__ import annotations

import numpy as np
import pytest

from robowalk_pin._stats import median, percentile

RNG = np.random.default_rng(7)


@pytest.mark.parametrize("n", [1, 2, 3, 10, 11, 1000])
def test_median_and_percentiles_equal_numpy(n):
    x = RNG.normal(size=n) * 10.0 ** RNG.integers(-3, 4)
    assert median(x) == pytest.approx(float(np.median(x)), rel=1e-15, abs=0)
    for q in (0.0, 1.0, 5.0, 20.0, 25.0, 50.0, 90.0, 95.0, 99.5, 100.0):
        assert percentile(x, q) == pytest.approx(float(np.percentile(x, q)), rel=1e-14, abs=1e-300)


def test_ties_lists_and_two_dimensional_samples():
    x = [[3.0, 1.0, 1.0], [2.0, 2.0, 7.0]]
    assert median(x) == float(np.median(x)) and percentile(x, 30) == float(np.percentile(x, 30))


def test_nan_and_empty_give_nan():
    assert np.isnan(median([1.0, np.nan, 2.0])) and np.isnan(percentile([np.nan, 1.0], 50))
    assert np.isnan(median([])) and np.isnan(percentile(np.empty(0), 10))


def test_a_percentile_outside_0_100_is_refused():
    from robowalk_pin.errors import ParameterError

    with pytest.raises(ParameterError, match="between 0 and 100"):
        percentile([1.0, 2.0], 101)
