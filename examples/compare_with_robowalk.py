"""Compare the built-in gait without and with RoboWalk (support a third of body weight) and print the result."""

from __future__ import annotations

import robowalk_pin as rw


def main() -> dict:
    """Run the comparison on the built-in gait; print and return its summary."""
    human = rw.HumanModel.paper()
    result = rw.compare(human, rw.RoboWalk.paper(), rw.normal_gait(), support=1 / 3)
    summary = result.summary()
    print(f"felt-load reduction in single support: {100 * summary['felt_load_reduction_ssp']:.1f} %")
    peaks = summary["peak_joint_torque_Nm"]
    for joint, peak in peaks["without"].items():
        print(f"{joint:<8} peak |τ| {peak:6.1f} N·m without, {peaks['with'][joint]:6.1f} with")
    motor = summary["motor"]
    print(f"motor: {motor['peak_torque_Nm']:.1f} N·m peak, {motor['peak_speed_rpm']:.1f} rpm peak, "
          f"{motor['peak_power_W']:.1f} W peak")
    return summary


if __name__ == "__main__":
    main()
