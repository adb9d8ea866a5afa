"""The NumPy interpolating spline against scipy.interpolate.make_interp_spline (values and derivatives)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import interpolate

from robowalk_pin.motion.bspline import interpolating_derivatives


@pytest.mark.parametrize("k", [1, 3, 5])
@pytest.mark.parametrize("n", [8, 40, 151])
def test_equals_scipy(k, n):
    rng = np.random.default_rng(n + k)
    x = np.sort(rng.uniform(0.0, 2.0, n))
    x[0], x[-1] = 0.0, 2.0
    y = np.column_stack([np.sin(3 * x), x**3, rng.normal(size=n)])
    ours = interpolating_derivatives(x, y, k, min(2, k))
    spline = interpolate.make_interp_spline(x, y, k=k, axis=0)
    for nu, got in enumerate(ours):
        ref = spline.derivative(nu)(x) if nu else spline(x)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-8 * max(1.0, np.abs(ref).max()))
