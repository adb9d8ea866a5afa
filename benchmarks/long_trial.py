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


_STREAMED = """
import resource, sys, time
from robowalk_pin.cli import main
t0 = time.perf_counter()
rc = main(["compare", sys.argv[1], "--out", sys.argv[2], "--json", "--no-figures"])
print("RESULT", time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, flush=True)
sys.exit(rc)
"""

_STREAMED_ID = """
import json, resource, sys, time
from robowalk_pin.pipeline.long_inverse import run_long_inverse
t0 = time.perf_counter()
run = run_long_inverse("paper", sys.argv[1], sys.argv[2])
print("USAGE", json.dumps(run.streamed))
print("RESULT", time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, flush=True)
"""

_IN_MEMORY = """
import resource, sys, time
import robowalk_pin as rw
human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
gait = rw.Gait.from_file(sys.argv[1])
rw.compare_long(human, exo, gait.slice(0, 12000))  # the kernels loaded
t0 = time.perf_counter()
result = rw.compare_long(human, exo, gait)
print("RESULT", time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, flush=True)
"""


def _child(code: str, *args: str, usage: bool = False):
    """(wall time of the child process [s], its own timing [s], its peak RSS [MiB]) of ``python -c code args``.

    With ``usage``, also the dict the child printed after ``USAGE``.
    """
    import json
    import subprocess
    import time

    t0 = time.perf_counter()
    run = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    inner, peak_kb = run.stdout.rsplit("RESULT", 1)[1].split()
    if usage:
        used = json.loads(run.stdout.rsplit("USAGE", 1)[1].split("\n", 1)[0])
        return wall, float(inner), int(peak_kb) / 1024, used
    return wall, float(inner), int(peak_kb) / 1024


def bench_long_trials(sizes=(100_000, 1_000_000), in_memory_up_to: int = 1_000_000, work: str | None = None) -> dict:
    """Peak RSS and frames/s of long trials (issue 20), each in its own process.

    * ``streamed``: ``robowalk compare LONG.mot --no-figures`` as a whole process, from reading the file to the
      finished report (:mod:`robowalk_pin.pipeline.long_trial`): its wall time, frames/s, and the peak RSS of
      the process and of each worker process (from ``summary.json``), and their sum;
    * ``streamed_id``: the work of ``robowalk id paper LONG.mot``
      (:func:`~robowalk_pin.pipeline.long_inverse.run_long_inverse`: ``inverse_dynamics.sto`` and
      ``grf_estimated.mot`` written chunk by chunk) in a fresh process: its wall time, frames/s and the peak RSS
      of the process and of its workers;
    * ``compare_long_in_memory`` (up to ``in_memory_up_to`` frames): :func:`robowalk_pin.compare_long` in one
      process on the gait read whole (the call only, the kernels already loaded): its frames/s and the
      process's peak RSS (it returns the whole result: ~2 KB a frame).
    """
    import json
    import shutil
    import tempfile

    root = Path(work) if work else Path(tempfile.mkdtemp(prefix="bench_long_"))
    out: dict = {"note": "wall time of the whole process for streamed; peak RSS per process [MiB]"}
    for n in sizes:
        path = write_long_trial(root / f"walk_{n}.mot", n)
        report = root / f"report_{n}"
        wall, inner, peak = _child(_STREAMED, str(path), str(report))
        summary = json.loads((report / "summary.json").read_text())
        workers = summary["streamed"]["peak_rss_MiB"]["workers"]
        entry = {"frames": n, "streamed": {"wall_s": wall, "frames_per_s": n / wall, "peak_rss_MiB": peak,
                                           "workers_peak_rss_MiB": workers, "sum_peak_rss_MiB": peak + sum(workers),
                                           "cpu_s": summary["streamed"]["cpu_s"],
                                           "report_GB": sum(f.stat().st_size for f in report.iterdir()) / 1e9,
                                           "checks_passed": all(summary["checks_passed"].values())}}
        shutil.rmtree(report, ignore_errors=True)
        wall, _, peak, used = _child(_STREAMED_ID, str(path), str(report), usage=True)
        workers = used["peak_rss_MiB"]["workers"]
        entry["streamed_id"] = {"wall_s": wall, "frames_per_s": n / wall, "peak_rss_MiB": peak,
                                "workers_peak_rss_MiB": workers, "sum_peak_rss_MiB": peak + sum(workers),
                                "report_GB": sum(f.stat().st_size for f in report.iterdir()) / 1e9}
        shutil.rmtree(report, ignore_errors=True)
        if n <= in_memory_up_to:
            _, inner, peak = _child(_IN_MEMORY, str(path))
            entry["compare_long_in_memory"] = {"call_s": inner, "frames_per_s": n / inner, "peak_rss_MiB": peak}
        path.unlink()
        out[f"{n:.0e}".replace("+0", "")] = entry
        print(f"long_trials {n}: {json.dumps(entry)}", flush=True)
    if not work:
        shutil.rmtree(root, ignore_errors=True)
    return out
