"""Every writing command follows the ``--out`` rule and never writes over an input (issue 19, item 4)."""

from __future__ import annotations

import concurrent.futures as cf
import json
import shutil

import pytest

import robowalk_pin as rw
from robowalk_pin.cli import main
from robowalk_pin.errors import ReportLockedError
from robowalk_pin.io.report_dir import ReportLock
from robowalk_pin.pipeline.batch import run_batch
from robowalk_pin.pipeline.batch_trial import TRIAL_SUFFIXES, trial_names


@pytest.fixture(scope="module")
def gait_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("gait") / "walk.csv"
    rw.normal_gait(cycles=1).to_csv(path)
    return path


def test_play_html_never_replaces_its_input_gait(tmp_path, gait_csv, capsys):
    trial = tmp_path / "walk.csv"
    shutil.copy(gait_csv, trial)
    before = trial.read_bytes()
    assert main(["play", str(trial), "--html", str(trial)]) == 2
    assert trial.read_bytes() == before
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is an input" in err[0]


def test_play_html_replaces_its_own_file_only(tmp_path, capsys):
    html = tmp_path / "walk.html"
    html.write_text("<html>my own page</html>")
    assert main(["play", "--cycles", "1", "--html", str(html)]) == 2
    assert html.read_text() == "<html>my own page</html>"
    html.unlink()
    assert main(["play", "--cycles", "1", "--html", str(html)]) == 0
    assert main(["play", "--cycles", "1", "--html", str(html)]) == 0  # its own output: replaced
    assert html.read_text().endswith(rw.viewer.player.HTML_SIGNATURE)


def test_osim_does_not_overwrite_the_users_toml(tmp_path, data_dir, capsys):
    own = tmp_path / "subject01.toml"
    own.write_text("# my hand-tuned parameters\n")
    args = ["osim", str(data_dir / "subject01.osim"), "--out", str(tmp_path)]
    assert main(args) == 2
    assert own.read_text() == "# my hand-tuned parameters\n"
    assert "--force" in capsys.readouterr().err
    assert main([*args, "--force"]) == 0
    assert own.read_text().startswith("# Approximate parameters imported from")
    assert main(args) == 0  # now its own output: replaced without --force


def test_verify_json_refuses_a_file_that_is_not_its_output(tmp_path, capsys):
    target = tmp_path / "results.json"
    target.write_text('{"mine": 1}\n')
    assert main(["verify", "--no-engines", "--json", str(target)]) == 2
    assert json.loads(target.read_text()) == {"mine": 1}
    assert "--force" in capsys.readouterr().err
    from robowalk_pin.cli.commands import _ours_verify_json

    target.write_text(json.dumps({"rnea_vs_newton_euler_max_abs": 1e-14, "comparisons": [], "passed": True}))
    assert _ours_verify_json(target)


def test_batch_trial_names_stay_inside_trials():
    names = trial_names(["..mot", "../x.mot", "...mot", "a/.hidden.csv", "a/b c.csv"])
    for name in names:
        assert name not in ("", ".", "..") and "/" not in name and not name.startswith(".")
    assert ".mot" in TRIAL_SUFFIXES


def test_a_batch_trial_named_dotdot_writes_inside_its_folder_and_force_keeps_user_files(tmp_path, gait_csv):
    data = tmp_path / "data"
    data.mkdir()
    trial = data / "..csv"  # stem "."
    shutil.copy(gait_csv, trial)
    out = tmp_path / "out"
    with cf.ThreadPoolExecutor(max_workers=1) as pool:
        result = run_batch([trial], out, jobs=1, progress=False, executor=pool)
    assert result.ok
    folder = out / "trials" / result.rows[0]["name"]
    assert folder.parent == out / "trials" and (folder / "summary.json").is_file()
    assert not (out / "trials" / "summary.json").exists() and not (out / "summary.json.tmp").exists()
    (folder / ".my_notes").write_text("keep me")
    (folder / "plot.py").write_text("keep me too")
    with cf.ThreadPoolExecutor(max_workers=1) as pool:
        again = run_batch([trial], out, jobs=1, progress=False, executor=pool, force=True)
    assert again.computed == [trial]
    assert (folder / ".my_notes").read_text() == "keep me" and (folder / "plot.py").is_file()


def test_a_second_batch_into_the_same_folder_is_refused(tmp_path, gait_csv):
    out = tmp_path / "out"
    with ReportLock(out), pytest.raises(ReportLockedError, match="another robowalk process"):
        run_batch([gait_csv], out, jobs=1, progress=False)
