"""Human-only inverse dynamics of the built-in normal gait, with the three DSP distributions.

Run: ``python examples/human_inverse_dynamics.py``. Prints peak joint moments per method and the
whole-body Newton self-check.
"""

from __future__ import annotations

import numpy as np

import robowalk_pin as rw


def main() -> dict[str, dict[str, float]]:
    """Compare the DSP distributions on the default gait; returns peak |τ| per method and joint."""
    human = rw.HumanModel.paper()
    gait = rw.normal_gait()
    peaks = {}
    for method in rw.DSP_METHODS:
        result = rw.inverse_dynamics(human, gait, dsp=method)
        residual = rw.newton_residuals(human, gait, result.wrenches, result.sole_positions)
        peaks[method] = result.peak_torques()
        joints = ", ".join(f"{k} {v:6.1f}" for k, v in peaks[method].items())
        print(f"{method:>8}: peak |τ| [N·m] {joints}   Newton residual {np.abs(residual).max():.1e}")
    return peaks


if __name__ == "__main__":
    main()
