"""Classic inverse dynamics with measured ground reactions, like OpenSim's InverseDynamicsTool.

With every external load known (force plates), no contact solve is needed:

    τ = M(q) q̈ + h(q, q̇) − Σ_b J_bᵀ W_b

where W_b = (Fx, Fz, My) is the measured wrench on body b moved to the origin of b's frame
(``M_o = M_p + (p − o)_z F_x − (p − o)_x F_z``) and J_b the sagittal rows of that frame's
LOCAL_WORLD_ALIGNED Jacobian. The first three entries of τ are then the *residual* forces and
moment that the pelvis would need from nowhere (OpenSim's ``pelvis_tx_force``, ``pelvis_ty_force``,
``pelvis_tilt_moment``): the measure of how well kinematics, model and force plates agree.

:func:`write_inverse_dynamics_sto` writes τ in OpenSim's format and column names
(``<coordinate>_moment`` / ``<coordinate>_force``), so OpenSim users can diff it with their own.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._repr import short_repr
from ..conventions import OPENSIM_COORDINATES, OpenSimCoordinate
from ..errors import GaitDataError
from ..human.model import HumanModel
from ..io.storage import write_storage
from ..motion.gait import Gait

__all__ = [
    "MeasuredInverseDynamics", "measured_inverse_dynamics", "write_inverse_dynamics_sto",
    "opensim_generalized_forces",
]

#: Column order of OpenSim's ID output for the Gait10dof18musc coordinates.
_OPENSIM_ORDER = ("pelvis_tilt", "pelvis_tx", "pelvis_ty", "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
                  "hip_flexion_l", "knee_angle_l", "ankle_angle_l", "lumbar_extension")


@dataclass(frozen=True)
class MeasuredInverseDynamics:
    """Result of :func:`measured_inverse_dynamics`.

    Attributes:
        time: (N,) [s].
        tau: (N, 10) generalised forces in our coordinate order; ``tau[:, :3]`` are the pelvis
            residuals (Fx, Fz [N], M_y [N·m] about the base origin).
        joint_names: our 10 coordinate names.
        loads: body → (points (N, 2), wrenches (N, 3)) as applied.
    """

    __repr__ = short_repr

    time: np.ndarray
    tau: np.ndarray
    joint_names: tuple[str, ...]
    loads: dict[str, tuple[np.ndarray, np.ndarray]]

    @property
    def residuals(self) -> np.ndarray:
        """(N, 3) pelvis residual force x, z [N] and moment [N·m]."""
        return self.tau[:, :3]


def measured_inverse_dynamics(human: HumanModel, gait: Gait, loads: dict[str, tuple[np.ndarray, np.ndarray]],
                              exact_knee: bool = True) -> MeasuredInverseDynamics:
    """τ = rnea(q, q̇, q̈) − Σ J_bᵀ W_b with the measured wrenches (module docstring).

    For a model imported from OpenSim whose knees translate with the knee angle, ``exact_knee``
    puts that translation back as prescribed coordinates (:mod:`robowalk_pin.human.knee_coupling`), so
    the result is OpenSim's generalised forces of the same model.

    Args:
        human: the model; each key of ``loads`` must be one of its body frames (e.g. ``"foot_r"``).
        gait: the motion with its pelvis translation (from the trial, not estimated).
        loads: body frame → (points (N, 2) x, z, wrenches (N, 3) Fx, Fz, My about those points), world axes.
        exact_knee: use the coupled knee of an OpenSim import (ignored for other models).

    Raises:
        GaitDataError: the gait has no pelvis translation, or a load has the wrong shape.
    """
    if not gait.has_base_translation:
        raise GaitDataError("inverse dynamics with measured ground reactions needs the pelvis translation "
                            "(pelvis_tx/pelvis_ty) in the motion file", source=gait.source)
    n = gait.n_frames
    model = human.model
    ids = {}
    for body, (p, w) in loads.items():
        if not model.existFrame(body):
            raise GaitDataError(f"load applied to unknown body '{body}'", source=gait.source)
        if np.shape(p) != (n, 2) or np.shape(w) != (n, 3):
            raise GaitDataError(f"load on '{body}' must have points (N, 2) and wrenches (N, 3) with N={n}, got "
                                f"{np.shape(p)} and {np.shape(w)}", source=gait.source)
        ids[body] = model.getFrameId(body)
    if exact_knee and getattr(human, "imported", None) is not None:
        from ..human.knee_coupling import CoupledKneeModel

        if getattr(human, "_coupled_knee", None) is None:
            human._coupled_knee = CoupledKneeModel(human)
        tau = human._coupled_knee.inverse_dynamics(gait.q, gait.v, gait.a, loads)
        return MeasuredInverseDynamics(time=gait.time.copy(), tau=tau, joint_names=human.coordinate_names,
                                       loads={k: (np.asarray(v[0]), np.asarray(v[1])) for k, v in loads.items()})
    tau = human.tree.rnea_with_point_loads(gait.q, gait.v, gait.a, {fid: loads[body] for body, fid in ids.items()})
    return MeasuredInverseDynamics(time=gait.time.copy(), tau=tau, joint_names=human.coordinate_names,
                                   loads={k: (np.asarray(v[0]), np.asarray(v[1])) for k, v in loads.items()})


def opensim_generalized_forces(tau: np.ndarray, joint_names: tuple[str, ...],
                               mapping: tuple[OpenSimCoordinate, ...] = OPENSIM_COORDINATES
                               ) -> tuple[list[str], np.ndarray]:
    """Our τ as OpenSim generalised forces: labels ``<coordinate>_moment``/``_force`` and ``sign × τ``.

    Returns:
        (labels, values (N, len(labels))) in OpenSim's column order of its ID output (pelvis first).
    """
    rank = {name: k for k, name in enumerate(_OPENSIM_ORDER)}
    order = sorted(mapping, key=lambda c: rank.get(c.opensim, len(rank)))
    labels, cols = [], []
    for c in order:
        labels.append(f"{c.opensim}_{'moment' if c.is_angle else 'force'}")
        cols.append(c.sign * tau[:, joint_names.index(c.ours)])
    return labels, np.column_stack(cols)


def write_inverse_dynamics_sto(path: str | Path, result: MeasuredInverseDynamics,
                               mapping: tuple[OpenSimCoordinate, ...] = OPENSIM_COORDINATES) -> Path:
    """Write τ as OpenSim's ``Inverse Dynamics Generalized Forces`` storage file (atomically)."""
    labels, values = opensim_generalized_forces(result.tau, result.joint_names, mapping)
    write_storage(path, labels, result.time, values, name="Inverse Dynamics Generalized Forces", in_degrees=False)
    return Path(path)
