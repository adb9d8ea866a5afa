"""Benchmark robowalk-pin in one process, one run, on this machine: ``python benchmarks/bench.py [--json FILE]``.

Reports median and p99 per-frame times [µs] and ratios for:

* human inverse dynamics with measured ground reactions on the subject01 trial, against OpenSim's
  InverseDynamicsTool on the same trial and setup (its ``run()`` only; needs the opensim wheel and
  ../shared/data);
* full 3-D inverse dynamics with measured ground reactions on the Rajagopal 2016 walk (39 coordinates)
  against OpenSim's InverseDynamicsTool ``run()`` in the same process (key ``measured_id_rajagopal2016``);
* kinematics-only human inverse dynamics (SSP/DSP) on the built-in gait;
* the full with/without comparison (device IK, seat forces, augmented dynamics and its checks);
* one trajectory-kinematics pass of the worn tree (states and frame Jacobians for all frames) against
  the per-frame Pinocchio loop it replaced;
* one bare ``pin.rnea`` call on the human model (the floor Python code can approach), and the
  comparison-to-RNEA ratio with both timed round by round in the same few milliseconds;
* the non-recursive Newton–Euler formulation vs RNEA on planar chains of n = 4 … 64 links, with the
  fitted growth exponents;
* ``robowalk batch`` throughput with 1 and 2 processes;
* the real-time ``Controller.step`` latency over 100 000 calls;
* whole commands as processes (key ``whole_process``): ``robowalk --help``, ``robowalk id`` on subject01 with
  its plates beside a whole Python process that imports opensim and runs its InverseDynamicsTool on the same
  setup (the two alternated, the ratio taken run by run: the machine's speed drifts), ``robowalk compare`` on
  the built-in gait without and with its figures; medians of ``--process-runs`` runs (default 5);
* long trials (key ``long_trials``): peak RSS and frames/s of ``robowalk compare LONG.mot`` as a whole process
  (streamed chunk by chunk), of the streamed ``robowalk id`` and of ``compare_long`` in one process, at 10⁵ and
  10⁶ frames, and 10⁷ with ``--long-1e7`` (:func:`long_trial.bench_long_trials`).

It asserts nothing about speed: it measures and prints (and writes JSON with one key per figure).
"""

from __future__ import annotations

import argparse
import atexit
import gc
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import robowalk_pin as rw  # noqa: E402
from robowalk_pin.conventions import OPENSIM_FOOT_BODIES as FEET  # noqa: E402
from robowalk_pin.verification.chain import planar_chain  # noqa: E402
from robowalk_pin.verification.newton_euler import chain_inverse_dynamics  # noqa: E402

sys.path.insert(0, str(ROOT / "benchmarks"))
from long_trial import bench_long_trials  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "opensim_gait10dof18musc_subject01"


def _runs(fn, repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def _per_frame(times: list[float], frames: int) -> dict:
    per = np.array(times) / frames * 1e6
    return {"median_us": float(np.median(per)), "p99_us": float(np.percentile(per, 99)), "runs": len(times),
            "frames": frames}


def bench_measured_id(repeats: int) -> dict:
    """Ours (read + filter + measured-load ID with exact knees) vs OpenSim's InverseDynamicsTool.run()."""
    if not (DATA / "subject01.osim").is_file():
        return {"skipped": f"no reference data at {DATA}"}
    from robowalk_pin.dynamics.measured import measured_inverse_dynamics
    from robowalk_pin.io.external_loads import read_external_loads
    from robowalk_pin.io.force_plates import read_force_plates
    from robowalk_pin.io.plate_wrenches import body_wrenches

    human = rw.HumanModel.from_osim(DATA / "subject01.osim")
    loads_file, plates_file = read_external_loads(DATA / "subject01_walk_grf.xml"), read_force_plates(
        DATA / "subject01_walk_grf.mot")
    gait = rw.Gait.from_mot(DATA / "subject01_walk_IK.mot", filter="opensim")
    frames = gait.n_frames
    measured_inverse_dynamics(human, gait, body_wrenches(loads_file, plates_file, gait.time, FEET))  # warm-up

    def ours_end_to_end():
        g = rw.Gait.from_mot(DATA / "subject01_walk_IK.mot", filter="opensim")
        w = body_wrenches(read_external_loads(DATA / "subject01_walk_grf.xml"),
                          read_force_plates(DATA / "subject01_walk_grf.mot"), g.time, FEET)
        measured_inverse_dynamics(human, g, w)

    wrenches = body_wrenches(loads_file, plates_file, gait.time, FEET)
    out = {"ours_compute": _per_frame(_runs(lambda: measured_inverse_dynamics(human, gait, wrenches), repeats),
                                      frames),
           "ours_end_to_end": _per_frame(_runs(ours_end_to_end, repeats), frames)}
    try:
        import opensim as osim
    except ImportError:
        out["opensim"] = {"skipped": 'not installed: pip install "robowalk-pin[engines]"'}
        return out
    times = _opensim_id_runs(osim, DATA / "subject01.osim", DATA / "subject01_walk_IK.mot",
                             DATA / "subject01_walk_grf.xml", (0.0, 2.5), repeats)
    out["opensim"] = _per_frame(times, frames)
    out["speedup_compute"] = out["opensim"]["median_us"] / out["ours_compute"]["median_us"]
    out["speedup_end_to_end"] = out["opensim"]["median_us"] / out["ours_end_to_end"]["median_us"]
    return out


def _scratch(prefix: str) -> Path:
    """A new temporary folder, removed when the benchmark process exits (also after an error)."""
    path = Path(tempfile.mkdtemp(prefix=prefix))
    atexit.register(shutil.rmtree, path, True)
    return path


def _opensim_id_runs(osim, model_path: Path, motion: Path, loads: Path, window: tuple[float, float],
                     repeats: int) -> list[float]:
    """Wall times of OpenSim's InverseDynamicsTool.run() on a trial (6 Hz coordinate filter, muscles off)."""
    osim.Logger.setLevelString("error")
    workdir = _scratch("bench_osim_")
    model = osim.Model(str(model_path))
    model.initSystem()
    times = []
    for k in range(repeats):
        tool = osim.InverseDynamicsTool()
        tool.setModel(model)
        tool.setCoordinatesFileName(str(motion))
        tool.setLowpassCutoffFrequency(6.0)
        tool.setExternalLoadsFileName(str(loads))
        tool.setStartTime(window[0])
        tool.setEndTime(window[1])
        excluded = osim.ArrayStr()
        excluded.append("Muscles")
        tool.setExcludedForces(excluded)
        tool.setResultsDir(str(workdir))
        tool.setOutputGenForceFileName(f"id_{k}.sto")
        t0 = time.perf_counter()
        tool.run()
        times.append(time.perf_counter() - t0)
    return times


def bench_measured_id_rajagopal(repeats: int) -> dict:
    """Full 3-D measured-load ID of the Rajagopal 2016 walk (39 coordinates) vs OpenSim's tool, same process.

    ``ours_compute``: the solve on the read motion and plates; ``ours_end_to_end``: reading, filtering and
    differentiating the motion, reading the plates, then the solve (the model is built once, as OpenSim's
    tool gets its model built). OpenSim: ``InverseDynamicsTool.run()`` with the model set.
    """
    folder = DATA.parent / "opensim_rajagopal2016_walk"
    if not (folder / "subject_scaled_walk.osim").is_file():
        return {"skipped": f"no reference data at {folder}"}
    from robowalk_pin.dynamics.osim_inverse import osim_inverse_dynamics
    from robowalk_pin.human.osim_tree import OsimTree
    from robowalk_pin.io.external_loads import read_external_loads
    from robowalk_pin.io.force_plates import read_force_plates
    from robowalk_pin.io.plate_wrenches import ground_wrenches
    from robowalk_pin.motion.osim_motion import OsimMotion

    tree = OsimTree.from_file(folder / "subject_scaled_walk.osim")

    def prepare():
        motion = OsimMotion.from_file(folder / "walk_IK.mot", tree)
        loads = read_external_loads(folder / "walk_grf.xml")
        return motion, ground_wrenches(loads, read_force_plates(loads.datafile), motion.time)

    motion, wrenches = prepare()
    osim_inverse_dynamics(tree, motion, wrenches)  # warm-up (compiled kernels)
    frames = motion.n_frames
    out = {"ours_compute": _per_frame(_runs(lambda: osim_inverse_dynamics(tree, motion, wrenches), repeats), frames),
           "ours_end_to_end": _per_frame(_runs(lambda: osim_inverse_dynamics(tree, *prepare()), repeats), frames),
           "coordinates": len(tree.coordinates), "expanded_axes": tree.model.nv}
    try:
        import opensim as osim
    except ImportError:
        out["opensim"] = {"skipped": 'not installed: pip install "robowalk-pin[engines]"'}
        return out
    times = _opensim_id_runs(osim, folder / "subject_scaled_walk.osim", folder / "walk_IK.mot",
                             folder / "walk_grf.xml", (0.0, 2.37), max(3, repeats // 3))
    out["opensim"] = _per_frame(times, frames)
    out["speedup_compute"] = out["opensim"]["median_us"] / out["ours_compute"]["median_us"]
    out["speedup_end_to_end"] = out["opensim"]["median_us"] / out["ours_end_to_end"]["median_us"]
    return out


def bench_kinematic_id(repeats: int) -> dict:
    """Kinematics-only SSP/DSP inverse dynamics on the built-in gait (smooth DSP)."""
    human = rw.HumanModel.paper()
    gait, _ = rw.prepare_gait(human, rw.normal_gait())
    rw.inverse_dynamics(human, gait)
    return _per_frame(_runs(lambda: rw.inverse_dynamics(human, gait), repeats), gait.n_frames)


def bench_comparison(repeats: int) -> dict:
    """The full with/without comparison per frame."""
    human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
    gait, _ = rw.prepare_gait(human, rw.normal_gait())
    rw.compare(human, exo, gait)
    return _per_frame(_runs(lambda: rw.compare(human, exo, gait), repeats), gait.n_frames)


def bench_trajectory_kinematics(repeats: int) -> dict:
    """One kinematics pass of the worn tree over the built-in gait, ours vs a per-frame Pinocchio loop.

    The pass: the state with v, a, then the sagittal Jacobian and motion of the worn model's named frames
    (ours compiled, all frames at once; Pinocchio one configuration per call).
    """
    human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
    result = rw.compare(human, exo, rw.normal_gait())
    g, m = result.without.gait, result.motion
    q, v, a = np.hstack([g.q, m.q]), np.hstack([g.v, m.v]), np.hstack([g.a, m.a])
    worn = rw.WornModel(human, exo)
    fids = list(worn.frame_ids.values())
    tree = worn.tree
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def ours():
        state = tree.state(q, v, a)
        return [state.sagittal_jacobian(f) for f in fids], [state.frame_point_motion(f) for f in fids]

    def pinocchio_loop():
        model, data = worn.model, worn.data
        for i in range(q.shape[0]):
            pin.forwardKinematics(model, data, q[i], v[i], a[i])
            pin.computeJointJacobians(model, data, q[i])
            pin.updateFramePlacements(model, data)
            for f in fids:
                pin.getFrameJacobian(model, data, f, lwa)
                pin.getFrameVelocity(model, data, f, lwa)
                pin.getFrameClassicalAcceleration(model, data, f, lwa)

    ours()
    out = {"frames_of_interest": len(fids), "ours": _per_frame(_runs(ours, repeats), g.n_frames),
           "pinocchio_per_frame_loop": _per_frame(_runs(pinocchio_loop, max(3, repeats // 3)), g.n_frames)}
    out["speedup"] = out["pinocchio_per_frame_loop"]["median_us"] / out["ours"]["median_us"]
    return out


def bench_interleaved_ratio(rounds: int = 15, calls: int = 2000) -> dict:
    """The comparison per frame over one ``pin.rnea`` call, both timed in the same few milliseconds.

    On a shared machine whose speed drifts over seconds, the two medians of separate runs can come from
    different speeds; here each round times one comparison and then ``calls`` RNEA calls.
    """
    human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
    gait, _ = rw.prepare_gait(human, rw.normal_gait())
    q, v, a = gait.q[100], gait.v[100], gait.a[100]
    model, data = human.model, human.data
    rw.compare(human, exo, gait)
    ratios, per_frame, per_call = [], [], []
    for _ in range(rounds):
        t0 = time.perf_counter()
        rw.compare(human, exo, gait)
        frame = (time.perf_counter() - t0) / gait.n_frames
        t0 = time.perf_counter()
        for _ in range(calls):
            pin.rnea(model, data, q, v, a)
        call = (time.perf_counter() - t0) / calls
        ratios.append(frame / call)
        per_frame.append(frame * 1e6)
        per_call.append(call * 1e6)
    return {"median_ratio": float(np.median(ratios)), "ratios": ratios, "comparison_us": per_frame,
            "rnea_us": per_call}


def bench_rnea(calls: int = 100_000) -> dict:
    """One bare pin.rnea call on the 10-DoF human."""
    human = rw.HumanModel.paper()
    gait, _ = rw.prepare_gait(human, rw.normal_gait())
    q, v, a = gait.q[100], gait.v[100], gait.a[100]
    model, data = human.model, human.data
    lat = np.empty(calls)
    pc = time.perf_counter_ns
    for i in range(calls):
        t0 = pc()
        pin.rnea(model, data, q, v, a)
        lat[i] = pc() - t0
    lat /= 1000.0
    return {"median_us": float(np.median(lat)), "p99_us": float(np.percentile(lat, 99)), "calls": calls}


def bench_chains(sizes=(4, 8, 16, 32, 64), repeats: int = 200) -> dict:
    """Non-recursive Newton–Euler vs RNEA on planar chains; growth exponents from a log–log fit."""
    rng = np.random.default_rng(0)
    out = {"n": list(sizes), "newton_euler_us": [], "rnea_us": [], "max_abs_difference": []}
    for n in sizes:
        m, L = rng.uniform(0.5, 2.0, n), rng.uniform(0.1, 0.5, n)
        q, v, a = (rng.uniform(-1, 1, n) for _ in range(3))
        model = planar_chain(m, L)
        data = model.createData()
        out["max_abs_difference"].append(float(np.abs(pin.rnea(model, data, q, v, a)
                                                      - chain_inverse_dynamics(m, L, q, v, a)).max()))
        ne_t = statistics.median(_runs(lambda m=m, L=L, q=q, v=v, a=a: chain_inverse_dynamics(m, L, q, v, a),
                                       repeats))
        rn_t = statistics.median(_runs(lambda model=model, data=data, q=q, v=v, a=a: pin.rnea(model, data, q, v, a),
                                       repeats * 10))
        out["newton_euler_us"].append(ne_t * 1e6)
        out["rnea_us"].append(rn_t * 1e6)
    logn = np.log(np.array(sizes, dtype=float))
    for key in ("newton_euler", "rnea"):
        upper = np.log(np.array(out[f"{key}_us"][-3:]))  # the large-n end shows the asymptote
        out[f"{key}_exponent"] = float(np.polyfit(logn[-3:], upper, 1)[0])
        out[f"{key}_exponent_all"] = float(np.polyfit(logn, np.log(np.array(out[f"{key}_us"])), 1)[0])
    return out


def bench_batch(trials: int = 8, repeats: int = 3) -> dict:
    """Throughput of ``robowalk batch`` [trials/s] with 1 and 2 processes on copies of the built-in gait.

    Each is the median wall time of ``repeats`` runs.
    """
    from robowalk_pin.pipeline.batch import run_batch

    work = _scratch("bench_batch_")
    gait = rw.normal_gait()
    files = [gait.to_csv(work / "trials" / f"t{i:02d}.csv") for i in range(trials)]
    out = {"trials": trials, "frames_per_trial": gait.n_frames, "repeats": repeats}
    run_batch(files[:2], work / "warmup", jobs=2, force=True, progress=False)  # start the fork server once
    for jobs in (1, 2):
        walls, failed = [], 0
        for rep in range(repeats):  # a run is a few seconds on a shared machine: the median of a few
            t0 = time.perf_counter()
            result = run_batch(files, work / f"out{jobs}_{rep}", jobs=jobs, force=True, progress=False)
            walls.append(time.perf_counter() - t0)
            failed += len(result.errors)
        wall = statistics.median(walls)
        out[f"jobs_{jobs}_trials_per_s"] = trials / wall
        out[f"jobs_{jobs}_wall_s"] = wall
        out[f"jobs_{jobs}_wall_runs_s"] = walls
        out[f"jobs_{jobs}_failed"] = failed
    out["speedup_2_vs_1"] = out["jobs_2_trials_per_s"] / out["jobs_1_trials_per_s"]
    out.update(_batch_on_dask(files, work, repeats))
    return out


def _batch_on_dask(files: list[Path], work: Path, repeats: int) -> dict:
    """The same batch on a local Dask cluster (``LocalCluster``, 2 worker processes of 1 thread each).

    The cluster is started once, outside the timing (a user's cluster is running before the batch); each run
    submits every trial at once (``jobs = len(files)``) and lets the scheduler place them.
    """
    try:
        from distributed import LocalCluster
    except ImportError:
        return {"dask_skipped": "distributed is not installed"}
    from robowalk_pin.pipeline.batch import dask_executor, run_batch

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with dask_executor(cluster.scheduler_address) as (_, executor):
            run_batch(files[:2], work / "dask_warmup", executor=executor, jobs=2, force=True, progress=False)
            walls, failed = [], 0
            for rep in range(repeats):
                t0 = time.perf_counter()
                result = run_batch(files, work / f"dask_{rep}", executor=executor, jobs=len(files), force=True,
                                   progress=False)
                walls.append(time.perf_counter() - t0)
                failed += len(result.errors)
    wall = statistics.median(walls)
    return {"dask_2_workers_trials_per_s": len(files) / wall, "dask_2_workers_wall_s": wall,
            "dask_2_workers_wall_runs_s": walls, "dask_2_workers_failed": failed}


def bench_realtime(calls: int = 100_000) -> dict:
    """Controller.step latency over ``calls`` calls cycling through the built-in gait (GC on, then off)."""
    from robowalk_pin.dynamics.realtime import Controller

    human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
    strategy = rw.PaperStrategy(dsp_split="equal")  # the controller's split (it cannot see the coming transfer)
    result = rw.compare(human, exo, rw.normal_gait(), strategy=strategy)
    g, contact = result.without.gait, result.without.contact
    controller = Controller(human, exo, strategy)
    n = g.n_frames
    worst = max(float(np.abs(controller.step(g.q[i], g.v[i], g.a[i], contact[i]) - result.seat.motor_torque[i]).max())
                for i in range(n))
    out = {"calls": calls, "max_abs_difference_vs_compare_Nm": worst}
    pc = time.perf_counter_ns
    for label, gc_off in (("gc_on", False), ("gc_off", True)):
        lat = np.empty(calls)
        if gc_off:
            gc.disable()
        try:
            for j in range(calls):
                i = j % n
                t0 = pc()
                controller.step(g.q[i], g.v[i], g.a[i], contact[i])
                lat[j] = pc() - t0
        finally:
            gc.enable()
        lat /= 1000.0
        out[label] = {"median_us": float(np.median(lat)), "p99_us": float(np.percentile(lat, 99)),
                      "max_us": float(lat.max())}
    return out


_OPENSIM_PROCESS = """
import sys, opensim as osim
osim.Logger.setLevelString("error")
model_path, motion, loads, out = sys.argv[1:5]
model = osim.Model(model_path)
model.initSystem()
tool = osim.InverseDynamicsTool()
tool.setModel(model)
tool.setCoordinatesFileName(motion)
tool.setLowpassCutoffFrequency(6.0)
tool.setExternalLoadsFileName(loads)
m = osim.Storage(motion)
tool.setStartTime(m.getFirstTime())
tool.setEndTime(m.getLastTime())
excluded = osim.ArrayStr()
excluded.append("Muscles")
tool.setExcludedForces(excluded)
tool.setResultsDir(out)
tool.setOutputGenForceFileName("id.sto")
tool.run()
"""


def _process_time(cmd: list[str]) -> float:
    """Wall time [s] of one whole process (its output discarded); raises if it fails.

    The child runs without ``PYTHONDONTWRITEBYTECODE`` (a developer's shell may set it): a user's install caches
    the compiled modules, and without the cache every process recompiles the package (~0.4 s here).
    """
    import subprocess

    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    return time.perf_counter() - t0


def bench_whole_process(runs: int = 5) -> dict:
    """Whole commands as processes (module docstring): medians [s] and run-by-run ratios against OpenSim."""
    robowalk = [sys.executable, "-m", "robowalk_pin"]
    work = _scratch("bench_process_")
    out: dict = {"runs": runs}
    _process_time([*robowalk, "compare", "--no-figures", "--out", str(work / "warm")])  # caches warm
    out["help_s"] = float(np.median([_process_time([*robowalk, "--help"]) for _ in range(runs)]))
    out["import_s"] = float(np.median([_process_time([sys.executable, "-c", "import robowalk_pin"])
                                       for _ in range(runs)]))
    out["python_startup_s"] = float(np.median([_process_time([sys.executable, "-c", "pass"]) for _ in range(runs)]))
    no_fig = [_process_time([*robowalk, "compare", "--no-figures", "--out", str(work / f"c{k}")]) for k in range(runs)]
    fig = [_process_time([*robowalk, "compare", "--out", str(work / f"f{k}")]) for k in range(runs)]
    out["compare_builtin_no_figures_s"] = float(np.median(no_fig))
    out["compare_builtin_with_figures_s"] = float(np.median(fig))
    out["figures_cost_s"] = out["compare_builtin_with_figures_s"] - out["compare_builtin_no_figures_s"]
    if not DATA.exists():
        out["id_subject01"] = {"skipped": f"no reference data at {DATA}"}
        return out
    files = [str(DATA / "subject01.osim"), str(DATA / "subject01_walk_IK.mot")]
    plates = ["--grf", str(DATA / "subject01_walk_grf.mot"), "--loads", str(DATA / "subject01_walk_grf.xml")]
    ours_cmd = lambda k: [*robowalk, "id", *files, *plates, "--out", str(work / f"id{k}")]  # noqa: E731
    try:
        import opensim  # noqa: F401
    except ImportError:
        out["id_subject01"] = {"ours_s": float(np.median([_process_time(ours_cmd(k)) for k in range(runs)])),
                               "opensim": {"skipped": 'not installed: pip install "robowalk-pin[engines]"'}}
        return out
    script = work / "opensim_id.py"
    script.write_text(_OPENSIM_PROCESS)
    theirs_cmd = [sys.executable, str(script), files[0], files[1], str(DATA / "subject01_walk_grf.xml"), str(work)]
    ours, theirs = [], []
    for k in range(runs):  # alternated: each ratio compares two neighbouring runs
        ours.append(_process_time(ours_cmd(k)))
        theirs.append(_process_time(theirs_cmd))
    ratios = [a / b for a, b in zip(ours, theirs, strict=True)]
    out["id_subject01"] = {"ours_s": float(np.median(ours)), "opensim_s": float(np.median(theirs)),
                           "ratio_median": float(np.median(ratios)), "ratios": ratios}
    return out


def main(argv: list[str] | None = None) -> dict:
    """Run every benchmark, print a table, optionally write JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default=None, metavar="FILE", help="write the results as JSON")
    parser.add_argument("--repeats", type=int, default=15, help="runs per whole-trial measurement (default 15)")
    parser.add_argument("--quick", action="store_true", help="fewer calls and trials (a smoke run)")
    parser.add_argument("--process-runs", type=int, default=5, help="runs per whole-process command (default 5)")
    parser.add_argument("--long-1e7", action="store_true",
                        help="long_trials: also 10^7 frames (~25 GB of disk, several minutes)")
    parser.add_argument("--only", action="append", default=None, metavar="KEY",
                        help="run only this benchmark (repeatable), e.g. --only whole_process")
    args = parser.parse_args(argv)
    calls = 10_000 if args.quick else 100_000
    long_sizes = (100_000, 1_000_000, *((10_000_000,) if args.long_1e7 else ()))
    results = {"machine": {"python": sys.version.split()[0], "pinocchio": pin.__version__}}
    steps = [("measured_id_subject01", lambda: bench_measured_id(max(3, args.repeats // 3))),
             ("measured_id_rajagopal2016", lambda: bench_measured_id_rajagopal(args.repeats)),
             ("kinematic_id_default_gait", lambda: bench_kinematic_id(args.repeats)),
             ("full_comparison_default_gait", lambda: bench_comparison(args.repeats)),
             ("trajectory_kinematics_worn_tree", lambda: bench_trajectory_kinematics(args.repeats)),
             ("bare_rnea", lambda: bench_rnea(calls)),
             ("comparison_over_rnea_interleaved", lambda: bench_interleaved_ratio()),
             ("chains_newton_euler_vs_rnea", lambda: bench_chains(repeats=50 if args.quick else 200)),
             ("batch_throughput", lambda: bench_batch(4 if args.quick else 20, 1 if args.quick else 3)),
             ("realtime_step", lambda: bench_realtime(calls)),
             ("whole_process", lambda: bench_whole_process(args.process_runs)),
             ("long_trials", lambda: bench_long_trials(long_sizes))]
    if args.only:
        unknown = sorted(set(args.only) - {k for k, _ in steps})
        if unknown:
            parser.error(f"unknown benchmark(s): {', '.join(unknown)}")
        steps = [(k, fn) for k, fn in steps if k in args.only]
    # the in-process figures are a long-lived process's steady state: the compiled kernels from the first call
    # (a fresh command on a short trial runs the NumPy twins instead: whole_process measures that in children)
    from robowalk_pin.multibody.kernels import use_compiled_kernels

    use_compiled_kernels()
    for key, fn in steps:
        t0 = time.perf_counter()
        results[key] = fn()
        print(f"{key}: {json.dumps(results[key], default=float)}  ({time.perf_counter() - t0:.1f} s)", flush=True)
    if "full_comparison_default_gait" not in results or "bare_rnea" not in results:
        if args.json:
            Path(args.json).write_text(json.dumps(results, indent=2, default=float) + "\n")
        return results
    full, rnea = results["full_comparison_default_gait"], results["bare_rnea"]
    results["ratios"] = {
        "full_comparison_per_frame_over_rnea": full["median_us"] / rnea["median_us"],
        "kinematic_id_per_frame_over_rnea": results["kinematic_id_default_gait"]["median_us"] / rnea["median_us"],
        "full_comparison_per_frame_over_rnea_interleaved": results["comparison_over_rnea_interleaved"]["median_ratio"],
    }
    print(f"ratios: {json.dumps(results['ratios'])}")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2, default=float) + "\n")
        print(f"json: {args.json}")
    return results


if __name__ == "__main__":
    main()
