"""Sweep the support fraction p: felt-load reduction and motor peak torque as the seat carries more."""

from __future__ import annotations

import robowalk_pin as rw


def main(fractions=(0.0, 0.1, 0.2, 1 / 3, 0.45)) -> list[dict]:
    """Run the with/without comparison on the built-in gait for each p; print and return one row per p."""
    human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
    gait = rw.normal_gait(cycles=2)
    rows = []
    print(f"{'p':>6}{'felt-load reduction':>22}{'motor peak [N·m]':>18}{'motor peak [rpm]':>18}")
    for p in fractions:
        s = rw.compare(human, exo, gait, support=p).summary()
        rows.append({"support": p, "reduction": s["felt_load_reduction_ssp"], "motor_Nm": s["motor"]["peak_torque_Nm"],
                     "motor_rpm": s["motor"]["peak_speed_rpm"]})
        r = rows[-1]
        print(f"{p:>6.3f}{100 * r['reduction']:>21.1f}%{r['motor_Nm']:>18.1f}{r['motor_rpm']:>18.1f}")
    return rows


if __name__ == "__main__":
    main()
