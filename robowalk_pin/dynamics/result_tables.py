"""Per-frame results as pandas tables (pandas is the optional ``dataframes`` extra).

:func:`comparison_dataframe` is :meth:`~robowalk_pin.dynamics.comparison.ComparisonResult.to_dataframe`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["comparison_dataframe"]


def comparison_dataframe(result, layout: str = "wide"):
    """A comparison's per-frame results as a DataFrame, ``wide`` or ``long`` (columns: ``to_dataframe``'s docstring).

    Raises:
        MissingDependencyError: pandas is not installed.
        ParameterError: an unknown ``layout``.
    """
    from ..errors import MissingDependencyError, ParameterError

    if layout not in ("wide", "long"):
        raise ParameterError("layout", f"must be 'wide' or 'long', got {layout!r}")
    try:
        import pandas as pd
    except ImportError:
        raise MissingDependencyError("pandas", 'pip install "robowalk-pin[dataframes]"') from None
    cols: dict[str, np.ndarray] = {"time": result.time, "phase": np.asarray(result.without.phase, dtype=int)}
    sides = ("r", "l")
    for case, r, felt in (("without", result.without, result.without.wrenches[:, :, 1]),
                          ("with", result.with_device, result.felt_load[:, :, 1])):
        for k, name in enumerate(r.joint_names):
            cols[f"{case}.tau.{name}"] = r.tau[:, k]
        for k, side in enumerate(sides):
            cols[f"{case}.grf_z.{side}"] = r.wrenches[:, k, 1]
            cols[f"{case}.felt_z.{side}"] = felt[:, k]
    for k, side in enumerate(sides):
        cols[f"motor.torque.{side}"] = result.seat.motor_torque[:, k]
        cols[f"motor.speed.{side}"] = result.seat.motor_speed_rpm[:, k]
    wide = pd.DataFrame(cols)
    if layout == "wide":
        return wide
    values = [c for c in wide.columns if c not in ("time", "phase")]
    long = wide.assign(frame=np.arange(len(wide))).melt(id_vars=["time", "frame", "phase"], value_vars=values,
                                                         var_name="column", value_name="value")
    parts = long.pop("column").str.split(".", n=2, expand=True)
    long.insert(3, "case", parts[0])
    long.insert(4, "quantity", parts[1])
    long.insert(5, "name", parts[2])
    return long
