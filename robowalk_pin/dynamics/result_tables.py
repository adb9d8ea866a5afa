"""Per-frame results as pandas tables or an xarray Dataset (the optional ``dataframes`` / ``xarray`` extras).

:func:`comparison_dataframe` is :meth:`~robowalk_pin.dynamics.comparison.ComparisonResult.to_dataframe`,
:func:`comparison_dataset` is :meth:`~robowalk_pin.dynamics.comparison.ComparisonResult.to_xarray`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["comparison_dataframe", "comparison_dataset"]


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


def comparison_dataset(result):
    """A comparison's per-frame results as an ``xarray.Dataset`` with named dimensions and units.

    Dimensions ``time`` [s], ``case`` (``without``, ``with``), ``coordinate`` (eq. 13 order) and ``side``
    (``r``, ``l``); variables ``tau`` (time, case, coordinate) [N·m or N], ``grf_z`` and ``felt_z``
    (time, case, side) [N] (the vertical ground reaction and felt load; without the device they are equal),
    ``motor_torque`` [N·m] and ``motor_speed`` [rpm] (time, side), ``phase`` (time; :class:`~robowalk_pin.motion.
    phases.Phase` values). The values are those of :func:`comparison_dataframe`'s wide table.

    Raises:
        MissingDependencyError: xarray is not installed.
    """
    from ..errors import MissingDependencyError

    try:
        import xarray as xr
    except ImportError:
        raise MissingDependencyError("xarray", 'pip install "robowalk-pin[xarray]"') from None
    wo, wi = result.without, result.with_device
    felt = np.stack([wo.wrenches[:, :, 1], result.felt_load[:, :, 1]], axis=1)
    grf = np.stack([wo.wrenches[:, :, 1], wi.wrenches[:, :, 1]], axis=1)
    data = {
        "tau": (("time", "case", "coordinate"), np.stack([wo.tau, wi.tau], axis=1), {"units": "N·m (N: pelvis_x/z)"}),
        "grf_z": (("time", "case", "side"), grf, {"units": "N", "long_name": "vertical ground reaction"}),
        "felt_z": (("time", "case", "side"), felt, {"units": "N", "long_name": "vertical felt load"}),
        "motor_torque": (("time", "side"), result.seat.motor_torque, {"units": "N·m"}),
        "motor_speed": (("time", "side"), result.seat.motor_speed_rpm, {"units": "rpm"}),
        "phase": (("time",), np.asarray(wo.phase, dtype=int), {"long_name": "support phase (robowalk_pin Phase)"}),
    }
    coords = {"time": ("time", result.time, {"units": "s"}), "case": ["without", "with"],
              "coordinate": list(wo.joint_names), "side": ["r", "l"]}
    return xr.Dataset(data, coords=coords, attrs={"body_weight_N": float(result.body_weight)})
