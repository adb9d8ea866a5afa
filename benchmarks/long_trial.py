"""Long trials for the benchmark and the tests: the built-in gait's cycle repeated, written as an OpenSim ``.mot``.

``python benchmarks/long_trial.py OUT.mot FRAMES`` writes a trial of FRAMES frames at 100 Hz. The built-in gait
(:func:`robowalk_pin.normal_gait`, 105 steps/min) is periodic: 7 strides take exactly 8 s = 800 frames, so
the trial is those 800 frames repeated, each repetition shifted forward by the distance walked in 8 s
(``pelvis_x``) and in time; angles in degrees (``inDegrees=yes``), the pelvis translation in metres. The file
is written block by block by robowalk's own table writer (:func:`robowalk_pin.io.stream_table.table_writer`),
so even 10⁷ frames (~1.9 GB) need no more memory than one block.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

#: Frames of the repeated block (7 strides at 105 steps/min and 100 Hz).
BLOCK = 800


def write_long_trial(path: str | Path, frames: int, *, rows: int = 100_000) -> Path:
    """Write the ``frames``-frame trial (module docstring) to ``path``; returns the path."""
    import robowalk_pin as rw
    from robowalk_pin.io.stream_table import table_writer

    gait = rw.normal_gait(cycles=7)
    assert gait.n_frames == BLOCK + 1 and abs(gait.time[BLOCK] - 8.0) < 1e-12
    block = gait.q[:BLOCK].copy()
    block[:, 2:] = np.degrees(block[:, 2:])
    step = float(gait.q[BLOCK, 0] - gait.q[0, 0])  # the distance walked in one block [m]
    head = ["long_trial", "version=1", f"nRows={frames}", f"nColumns={len(gait.coordinate_names) + 1}",
            "inDegrees=yes", "endheader"]
    with table_writer(path, gait.coordinate_names, sep="\t", head=head) as out:
        for a in range(0, frames, rows):
            b = min(frames, a + rows)
            k = np.arange(a, b)
            values = block[k % BLOCK].copy()
            values[:, 0] += (k // BLOCK) * step
            out.write(k * 0.01, values)
    return Path(path)


def main() -> None:
    """Command line: ``long_trial.py OUT FRAMES``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("frames", type=float)
    args = parser.parse_args()
    print(write_long_trial(args.out, int(args.frames)))


if __name__ == "__main__":
    main()
