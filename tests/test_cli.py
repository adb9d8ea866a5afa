"""The `robowalk` command line: main([...]) and the installed entry point."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time

import pytest

import robowalk_pin as rw
from robowalk_pin.cli import get_parser, main

SUMMARY_KEYS = {"frames", "duration_s", "support_fraction", "felt_load_reduction_ssp", "peak_joint_torque_Nm",
                "motor", "max_newton_residual_N", "dsp_method", "human_mass_kg", "device_mass_kg"}
JOINTS = {"hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l", "lumbar"}


def test_compare_default_gait(tmp_path, capsys):
    t0 = time.perf_counter()
    code = main(["compare", "--out", str(tmp_path / "out")])
    wall = time.perf_counter() - t0
    out = capsys.readouterr().out
    assert code == 0
    assert "hip_r" in out and "PASS" in out
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(summary)
    assert summary["frames"] == rw.normal_gait().n_frames
    assert summary["max_newton_residual_N"] < 1e-8
    assert summary["support_fraction"] == pytest.approx(1 / 3)
    assert set(summary["peak_joint_torque_Nm"]["without"]) == JOINTS == set(summary["peak_joint_torque_Nm"]["with"])
    assert {"peak_torque_Nm", "peak_speed_rpm", "rms_torque_Nm", "peak_power_W"} <= set(summary["motor"])
    # the table prints the same numbers the report stores
    assert f"{summary['peak_joint_torque_Nm']['without']['knee_r']:.2f}" in out
    assert f"{summary['peak_joint_torque_Nm']['with']['ankle_l']:.2f}" in out
    assert f"{summary['motor']['peak_torque_Nm']:.1f} N·m" in out
    csv = (tmp_path / "out" / "joint_torques.csv").read_text().splitlines()
    assert csv[0].startswith("time,tau_lumbar_without") and len(csv) == summary["frames"] + 1
    device = (tmp_path / "out" / "device.csv").read_text().splitlines()
    assert device[0].startswith("time,F1_r,F2_r") and len(device) == summary["frames"] + 1
    ground = (tmp_path / "out" / "ground_reactions.csv").read_text().splitlines()
    assert ground[0].startswith("time,fx_r_without,fz_r_without") and len(ground) == summary["frames"] + 1
    for name in ("joint_torques", "felt_load", "motor_torque_speed", "kinematics"):
        assert (tmp_path / "out" / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    print(f"\nrobowalk compare (in-process) wall time: {wall:.2f} s")


def test_compare_json_and_options(tmp_path, capsys):
    code = main(["compare", "--dsp", "qp", "--cycles", "2", "--cadence", "100", "--step-length", "0.55",
                 "--json", "--no-figures", "--out", str(tmp_path)])
    summary = json.loads(capsys.readouterr().out)
    assert code == 0 and summary["dsp_method"] == "qp"
    assert summary["duration_s"] == pytest.approx(2 * 120 / 100, abs=0.011)


def test_compare_model_from_toml(tmp_path, capsys):
    path = tmp_path / "subject.toml"
    rw.HumanParams.paper().replace(name="heavier").to_toml(path)
    text = path.read_text().replace("mass = 30.39", "mass = 40.0")
    path.write_text(text)
    assert main(["compare", "--model", str(path), "--json", "--no-figures", "--out", str(tmp_path / "o")]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["human_mass_kg"] == pytest.approx(56.7 - 30.39 + 40.0)
    assert summary["body_weight_N"] == pytest.approx((56.7 - 30.39 + 40.0) * 9.81)


def test_compare_support_and_strategy_options(tmp_path, capsys):
    assert main(["compare", "--cycles", "2", "--support", "0.2", "--strategy", "motor_limited", "--max-torque", "30",
                 "--dsp-split", "transition", "--json", "--no-figures", "--out", str(tmp_path)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["support_fraction"] == pytest.approx(0.2) and summary["strategy"] == "motor_limited"
    assert summary["motor"]["peak_torque_Nm"] <= 30.0 + 1e-9 and summary["motor"]["saturated_frames"] > 0


def test_motor_check_passes_with_the_example_spec(tmp_path, capsys):
    assert main(["motor", "--cycles", "2", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "PASS" in out and (tmp_path / "motor_check.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_motor_check_fails_with_a_small_motor(tmp_path, capsys):
    spec = rw.MotorSpec.example()
    small = tmp_path / "small.toml"
    rw.MotorSpec(**{**spec.__dict__, "gear_ratio": 20.0, "name": "too small"}).to_toml(small)
    assert main(["motor", "--cycles", "2", "--spec", str(small), "--out", str(tmp_path / "report")]) == 1
    assert "FAIL" in capsys.readouterr().out


def test_motor_spec_missing_field_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[motor]\nname = 'x'\nnominal_torque_Nm = 1.0\n")
    assert main(["motor", "--spec", str(bad), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "missing" in err and "\n" not in err


@pytest.mark.parametrize("argv, fragment", [
    (["compare", "/nonexistent/walk.mot"], "not found"),
    (["compare", "--model", "/nonexistent.toml"], "cannot read"),
    (["compare", "--step-length", "3.0"], "outside the walking range"),
])
def test_bad_input_exits_2_with_one_line(argv, fragment, tmp_path, capsys):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err and "Traceback" not in err


@pytest.mark.parametrize("argv", [["compare", "--dsp", "magic"], ["compare", "--cycles", "0"], ["nosuch"], [],
                                  ["compare", "--support", "1.0"], ["compare", "--support", "-0.1"],
                                  ["compare", "--strategy", "magic"], ["compare", "--max-torque", "0"]])
def test_bad_usage_exits_2(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2


def test_batch_three_trials_one_corrupt(tmp_path, capsys):
    for name in ("a", "b"):
        rw.normal_gait(cycles=2).to_csv(tmp_path / "trials" / f"{name}.csv")
    (tmp_path / "trials" / "corrupt.csv").write_text("time,pelvis_pitch\n0,garbage\n")
    out = tmp_path / "out"
    assert main(["batch", str(tmp_path / "trials"), "--jobs", "2", "--out", str(out)]) == 1
    rows = (out / "summary.csv").read_text().splitlines()
    errors = (out / "errors.csv").read_text().splitlines()
    assert len(rows) == 3 and len(errors) == 2 and "corrupt.csv" in errors[1]
    header = rows[0].split(",")
    for key in ("frames", "support_fraction", "felt_load_reduction_ssp", "peak_joint_torque_Nm.with.knee_r",
                "motor.peak_torque_Nm", "max_newton_residual_N"):
        assert key in header
    capsys.readouterr()
    assert main(["batch", str(tmp_path / "trials"), "--jobs", "2", "--out", str(out)]) == 1
    assert "2 skipped" in capsys.readouterr().out


def test_play_writes_self_contained_html(tmp_path, capsys):
    html = tmp_path / "walk.html"
    assert main(["play", "--cycles", "1", "--html", str(html)]) == 0
    text = html.read_text()
    assert "wrote" in capsys.readouterr().out and len(text) > 100_000
    assert "https://" not in text.replace("http://www.w3.org", "")


def test_help_is_complete():
    text = get_parser().format_help()
    choices = get_parser()._subparsers._group_actions[0].choices
    for command in ("compare", "batch", "verify", "motor", "id", "play", "osim"):
        assert command in text and command in choices
        assert len(choices[command].format_help()) > 300, command  # a description, not just usage
    sub = choices["compare"].format_help()
    for option in ("--model", "--device", "--support", "--strategy", "--dsp-split", "--dsp", "--out", "--json",
                   "--lowpass", "--speed", "--cadence", "--step-length", "--pdf", "--no-figures"):
        assert option in sub
    for command, options in (("batch", ("--jobs", "--force", "--out")), ("play", ("--html", "--no-device")),
                             ("verify", ("--json", "--out")), ("motor", ("--spec",)),
                             ("id", ("--grf", "--loads", "--lowpass", "--out"))):
        for option in options:
            assert option in choices[command].format_help(), (command, option)


def test_installed_entry_point(tmp_path):
    exe = shutil.which("robowalk")
    if exe is None:
        pytest.skip("robowalk entry point not on PATH (package not installed with pip)")
    t0 = time.perf_counter()
    proc = subprocess.run([exe, "compare", "--out", str(tmp_path)], capture_output=True, text=True, timeout=120)
    wall = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr
    assert "self-check" in proc.stdout
    print(f"\n`robowalk compare` wall time (fresh process): {wall:.2f} s")
    proc = subprocess.run([sys.executable, "-m", "robowalk_pin", "compare", "--help"], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and "--dsp" in proc.stdout


@pytest.mark.parametrize("argv", [["motor", "--cycles", "1", "--no-figures"], ["verify", "--no-engines"],
                                  ["play", "--cycles", "1", "--html", "walk.html"]])
def test_installed_entry_point_subcommands(argv, tmp_path):
    exe = shutil.which("robowalk")
    if exe is None:
        pytest.skip("robowalk entry point not on PATH (package not installed with pip)")
    proc = subprocess.run([exe, *argv, *(["--out", str(tmp_path / "out")] if argv[0] == "motor" else [])],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip()


@pytest.mark.parametrize("argv", [
    ["compare", "--support", "0.25", "--no-figures", "--out", "x"], ["motor", "--spec", "m.toml"],
    ["batch", "a.mot", "--jobs", "2"], ["design", "--out", "d"], ["play", "--html", "p.html"],
    ["--debug", "id", "m.osim", "g.mot", "--grf", "f.mot", "--strict"], ["osim", "m.osim", "--force"],
    ["verify", "--no-engines"]])
def test_the_parser_of_one_subcommand_parses_as_the_whole_parser(argv):
    """main() builds only the named subcommand's arguments; the command line must parse the same."""
    from robowalk_pin.cli import _COMMANDS, get_parser

    whole = get_parser()
    assert tuple(whole._subparsers._group_actions[0].choices) == _COMMANDS
    command = next(w for w in argv if not w.startswith("-"))
    assert vars(get_parser(command).parse_args(argv)) == vars(whole.parse_args(argv))


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_an_interrupt_that_surfaces_as_another_exception_exits_130(sig):
    """A signal that lands in a C extension's import can fail it with an ImportError, the KeyboardInterrupt lost:
    the command still reports an interruption (exit 130), not an internal error (3)."""
    import subprocess
    import sys

    code = f"""
import os, signal, sys, time
import robowalk_pin.cli as cli

def interrupted_import(args):
    try:
        os.kill(os.getpid(), signal.{sig})
        time.sleep(5)
    except KeyboardInterrupt:
        pass
    raise ImportError("initialization of an_extension raised unreported exception")

cli.__dict__["_cmd_id"] = interrupted_import
sys.exit(cli.main(["id", "m.osim", "walk.mot"]))
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 130, done.stderr
    assert done.stderr.strip().endswith("robowalk id: interrupted")
    plain = code.replace(f"os.kill(os.getpid(), signal.{sig})", "pass").replace("time.sleep(5)", "pass")
    done = subprocess.run([sys.executable, "-c", plain], capture_output=True, text=True, timeout=60)
    assert done.returncode == 3 and "internal error" in done.stderr  # without a signal it is an internal error
