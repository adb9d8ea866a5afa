"""Size the knee motor: the required torque–speed points against a motor + gearbox, and the ratio it needs."""

from __future__ import annotations

from pathlib import Path

import robowalk_pin as rw


def main(out_dir: str | Path | None = None, ratios=(60.0, 90.0, 120.0, 160.0)) -> dict:
    """Check the shipped example motor at several gear ratios; write the figure of the first that passes."""
    out = Path(out_dir) if out_dir is not None else Path(__file__).resolve().parent / "out"
    result = rw.compare(rw.HumanModel.paper(), rw.RoboWalk.paper(), rw.normal_gait(cycles=2))
    torque, rpm = result.seat.motor_torque, result.seat.motor_speed_rpm
    base = rw.MotorSpec.example()
    verdicts = {}
    for ratio in ratios:
        name = f"{base.name.split(' (')[0]} at {ratio:g}:1"
        spec = rw.MotorSpec(**{**base.__dict__, "gear_ratio": ratio, "name": name})
        check = rw.check_motor(spec, torque, rpm)
        verdicts[ratio] = check.passed
        print(f"ratio {ratio:>5g}:1  {'PASS' if check.passed else 'FAIL'}  "
              f"torque margin {100 * check.torque_margin:+.0f} %, speed margin {100 * check.speed_margin:+.0f} %, "
              f"thermal margin {100 * check.thermal_margin:+.0f} %")
    first = next((r for r in ratios if verdicts[r]), None)
    if first is not None:
        spec = rw.MotorSpec(**{**base.__dict__, "gear_ratio": first})
        path = rw.plot_motor_check(spec, torque, rpm, out / "motor_sizing.png")
        print(f"smallest passing ratio {first:g}:1 — figure {path}")
    return verdicts


if __name__ == "__main__":
    main()
