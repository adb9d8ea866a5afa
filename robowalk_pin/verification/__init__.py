"""Independent references and second engines: Newton–Euler, invariants, MuJoCo, OpenSim, ``verify``.

The MuJoCo and OpenSim modules each have a ``compare_with_pinocchio``; import it from its module.
"""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
    from .chain import planar_chain
    from .dsp_study import (
        COVERAGE_TOLERANCE,
        METHODS,
        MethodScore,
        dsp_method_study,
        event_timing,
        format_study,
        plate_coverage,
    )
    from .invariants import newton_residuals
    from .mjcf import MASSLESS_JOINT_MASS, mjcf_from_urdf
    from .mujoco import SITE_FRAMES, MujocoModel, relative_difference
    from .newton_euler import (
        DEVICE_UNKNOWNS,
        HUMAN_BODIES,
        chain_inverse_dynamics,
        device_kinematics,
        device_loads,
        human_inverse_dynamics,
        human_kinematics,
    )
    from .opensim import OPENSIM_SIGNS, WRENCH_METHODS, OpenSimHuman, build_opensim_human, opensim_inverse_dynamics
    from .verify import (
        ENGINE_INSTALL,
        Comparison,
        VerificationReport,
        device_sinusoid_gait,
        energy_residual,
        out_of_plane_motion,
        random_states,
        run_verification,
        sinusoidal_gait,
    )

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "planar_chain": ".chain",
    "COVERAGE_TOLERANCE": ".dsp_study",
    "METHODS": ".dsp_study",
    "MethodScore": ".dsp_study",
    "dsp_method_study": ".dsp_study",
    "event_timing": ".dsp_study",
    "format_study": ".dsp_study",
    "plate_coverage": ".dsp_study",
    "newton_residuals": ".invariants",
    "MASSLESS_JOINT_MASS": ".mjcf",
    "mjcf_from_urdf": ".mjcf",
    "SITE_FRAMES": ".mujoco",
    "MujocoModel": ".mujoco",
    "relative_difference": ".mujoco",
    "DEVICE_UNKNOWNS": ".newton_euler",
    "HUMAN_BODIES": ".newton_euler",
    "chain_inverse_dynamics": ".newton_euler",
    "device_kinematics": ".newton_euler",
    "device_loads": ".newton_euler",
    "human_inverse_dynamics": ".newton_euler",
    "human_kinematics": ".newton_euler",
    "OPENSIM_SIGNS": ".opensim",
    "WRENCH_METHODS": ".opensim",
    "OpenSimHuman": ".opensim",
    "build_opensim_human": ".opensim",
    "opensim_inverse_dynamics": ".opensim",
    "ENGINE_INSTALL": ".verify",
    "Comparison": ".verify",
    "VerificationReport": ".verify",
    "device_sinusoid_gait": ".verify",
    "energy_residual": ".verify",
    "out_of_plane_motion": ".verify",
    "random_states": ".verify",
    "run_verification": ".verify",
    "sinusoidal_gait": ".verify",
}

__all__ = [
    "COVERAGE_TOLERANCE",
    "Comparison",
    "DEVICE_UNKNOWNS",
    "ENGINE_INSTALL",
    "HUMAN_BODIES",
    "MASSLESS_JOINT_MASS",
    "METHODS",
    "MethodScore",
    "MujocoModel",
    "OPENSIM_SIGNS",
    "OpenSimHuman",
    "SITE_FRAMES",
    "VerificationReport",
    "WRENCH_METHODS",
    "build_opensim_human",
    "chain_inverse_dynamics",
    "device_kinematics",
    "device_loads",
    "device_sinusoid_gait",
    "dsp_method_study",
    "energy_residual",
    "event_timing",
    "format_study",
    "human_inverse_dynamics",
    "human_kinematics",
    "mjcf_from_urdf",
    "newton_residuals",
    "opensim_inverse_dynamics",
    "out_of_plane_motion",
    "planar_chain",
    "plate_coverage",
    "random_states",
    "relative_difference",
    "run_verification",
    "sinusoidal_gait",
]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
