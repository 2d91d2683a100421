"""Bad input on the command line and in study files: a clear error, a non-zero exit, no partial results.

Every case goes through ``mm_dyn.cli.main`` (what the ``mm-dyn`` script runs): argparse errors
exit with 2 and a usage line, mm-dyn errors return 2 with one ``mm-dyn: error:`` line naming the
option or key and the valid values, an interruption returns 130. Unwritable outputs are a file
standing where the directory should be (the suite may run as root, which ignores permissions).
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

import mm_dyn
from mm_dyn.cli import main
from mm_dyn.studies import RecordStore, StudyMismatchError, run_study
from mm_dyn.studies import study as study_module

CORPUS = Path(__file__).parent / "data" / "malformed"
DD = ("--left-wheel", "wheel_left", "--right-wheel", "wheel_right")
STUDY = (
    'name = "tiny"\nt_final = 0.05\ndt = 0.005\nsamples = 3\nseed = 2\nreferences = ["line"]\n'
    '[plant]\nrobot = "omni_3dof"\n[controllers.ct]\nkind = "computed_torque"\n'
)


def _run(argv, capsys) -> tuple[int, str]:
    """main(argv)'s exit status (argparse's SystemExit included) and its stderr."""
    return _run_out(argv, capsys)[:2]


def _run_out(argv, capsys) -> tuple[int, str, str]:
    """main(argv)'s exit status, stderr and stdout."""
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return code, captured.err, captured.out


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        ([], "the following arguments are required: COMMAND"),
        (["bogus"], "invalid choice: 'bogus'"),
        (["info"], "the following arguments are required: robot"),
        (["info", "planar_2dof", "--wheel-radius", "abc"], "invalid float value: 'abc'"),
        (["info", "planar_2dof", "--no-such-flag"], "unrecognized arguments: --no-such-flag"),
        (["check", "planar_2dof", "--samples", "0"], "--samples: 0 is below 1"),
        (["check", "planar_2dof", "--samples", "many"], "invalid integer 'many'"),
        (["reproduce", "sliding_mode"], "invalid choice: 'sliding_mode'"),
        (["reproduce", "all", "--jobs", "0"], "--jobs: 0 is below 1"),
        (["reproduce", "robustness", "--draws", "-4"], "--draws: -4 is below 1"),
        (["study", "s.toml", "--samples", "0"], "--samples: 0 is below 1"),
        (["study", "s.toml", "--workers", "-1"], "--workers: -1 is below 0"),
        (["study", "s.toml", "--checkpoint", "-1"], "--checkpoint: -1.0 is not a finite number of seconds"),
        (["study", "s.toml", "--checkpoint", "nan"], "--checkpoint: nan is not a finite number of seconds"),
    ],
)
def test_bad_flags_exit_2_with_a_usage_line(argv, fragment, capsys):
    code, err = _run(argv, capsys)
    assert code == 2
    assert fragment in err and "usage: mm-dyn" in err


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["info", "no_such_robot"], "bundled robots are"),
        (["info", "missing.urdf", "--left-wheel", "a", "--right-wheel", "b", "--end-effector", "t"], "no such file"),
        (["info", "."], "it is a directory"),
        (["info", "planar_2dof", "--end-effector", "nope"], "unknown frame 'nope'"),
        (["info", "planar_2dof", "--locked-joint", "nothing*"], "'nothing*'"),
        (["info", "planar_2dof", "--mecanum-wheels", "a,b"], "four joints"),
        (["info", "planar_2dof", "--left-wheel", "left_wheel_joint"], "a joint name"),
        (["check", "no_such_robot"], "bundled robots are"),
        (["view", "no_such_robot", "--html", "x.html"], "bundled robots are"),
        (["info", str(CORPUS / "billion_laughs.urdf"), *DD, "--end-effector", "tool"], "declares an XML entity"),
        (["view", str(CORPUS / "two_roots.urdf"), *DD, "--end-effector", "tool"], "are all roots"),
        (["study", "missing.toml"], "an existing TOML study file"),
        (["study", "."], "a readable TOML study file"),
    ],
)
def test_missing_or_wrong_inputs_return_2_with_one_error_line(argv, fragment, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, err = _run(argv, capsys)
    assert code == 2
    assert err.startswith("mm-dyn: error: ") and fragment in err, err


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["check", "planar_2dof", "--samples", "1", "--out", "{file}/sub"], "--out"),
        (["check", "planar_2dof", "--samples", "1", "--out", "{file}"], "--out"),
        (["reproduce", "sliding-mode", "--quick", "--out", "{file}/sub"], "--out"),
        (["reproduce", "all", "--quick", "--out", "{file}"], "--out"),
        (["view", "planar_2dof", "--html", "{file}/page.html"], "--html"),
        (["view", "planar_2dof", "--html", "{dir}"], "--html"),
        (["study", "{study}", "--workers", "0", "--out", "{file}/sub"], "out_dir"),
    ],
)
def test_an_unwritable_output_is_refused_before_any_work(argv, option, capsys, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("in the way")
    study = tmp_path / "s.toml"
    study.write_text(STUDY)
    argv = [a.format(file=blocker, dir=tmp_path, study=study) for a in argv]
    before = sorted(p.name for p in tmp_path.rglob("*"))
    code, err = _run(argv, capsys)
    assert code == 2
    assert err.startswith(f"mm-dyn: error: {option} = "), err
    assert "a directory mm-dyn can create and write" in err or "not a directory" in err, err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing written anywhere
    assert blocker.read_text() == "in the way"


@pytest.mark.parametrize(
    ("text", "key"),
    [
        (STUDY.replace('robot = "omni_3dof"', 'robot = "omni_3dof"\nfriction = "no"'), "plant.friction"),
        (STUDY.replace('robot = "omni_3dof"', 'robot = "omni_3dof"\nwheel_radius = "big"'), "plant.wheel_radius"),
        (STUDY.replace('robot = "omni_3dof"', 'robot = "omni_3dof"\nwheel_radius = -0.1'), "plant.wheel_radius"),
        (STUDY.replace('robot = "omni_3dof"', 'robot = "omni_3dof"\nend_effector = 3'), "plant.end_effector"),
        (STUDY.replace('robot = "omni_3dof"', "robot = 5"), "plant.robot"),
        (STUDY.replace('name = "tiny"', "name = 3"), "name"),
        (STUDY.replace("samples = 3", 'samples = "3"'), "samples"),
        (STUDY.replace("samples = 3", "samples = 2.5"), "samples"),
        (STUDY.replace("t_final = 0.05", 't_final = "1"'), "t_final"),
        (STUDY.replace("t_final = 0.05", "t_final = inf"), "t_final"),
        (STUDY.replace("dt = 0.005", "dt = nan"), "dt"),
        (STUDY.replace("seed = 2", "seed = -1"), "seed"),
        (STUDY.replace('references = ["line"]', "references = 5"), "references"),
        (STUDY.replace('kind = "computed_torque"', 'kind = "computed_torque"\nlam = "fast"'), "controllers.ct.lam"),
        (STUDY.replace('kind = "computed_torque"', 'kind = "computed_torque"\nlam = true'), "controllers.ct.lam"),
        (STUDY + 'conditions = "x"\n', "controllers.ct.conditions"),
        (STUDY.replace("[plant]", "conditions = 3\n[plant]"), "conditions"),
        (STUDY.replace("[plant]", "[[conditions]]\nkind = 3\n[plant]"), "conditions[0].kind"),
        ("t_final = = 1\n", "file"),
        ("\udcff", "file"),
    ],
)
def test_a_study_file_with_wrong_types_names_the_key(text, key, capsys, tmp_path):
    path = tmp_path / "s.toml"
    path.write_bytes(text.encode("utf-8", errors="surrogateescape"))
    code, err = _run(["study", str(path), "--workers", "0", "--out", str(tmp_path / "out")], capsys)
    assert code == 2
    assert err.startswith(f"mm-dyn: error: study description: {key} = "), err
    assert not (tmp_path / "out").exists()


def _interrupt_after(monkeypatch, count: int) -> None:
    """Make the study's executor yield ``count`` records, then raise KeyboardInterrupt (Ctrl-C)."""
    real = study_module.execute

    def execute(*args, **kwargs):
        for k, rec in enumerate(real(*args, **kwargs)):
            if k == count:
                raise KeyboardInterrupt
            yield rec

    monkeypatch.setattr(study_module, "execute", execute)


def test_an_interrupted_study_resumed_twice_equals_an_uninterrupted_one(tmp_path, capsys, monkeypatch):
    path = tmp_path / "s.toml"
    path.write_text(STUDY)
    out = tmp_path / "out"
    argv = ["study", str(path), "--workers", "0", "--out", str(out), "--no-progress", "--checkpoint", "0"]
    for done in (1, 2):  # interrupted twice, one more run stored each time
        with monkeypatch.context() as m:
            _interrupt_after(m, 1)
            code, err = _run(argv, capsys)
        assert code == 130 and "interrupted" in err and "complete = false" in err
        meta = json.loads((out / "study.json").read_text())
        assert (meta["complete"], meta["records"], meta["expected_records"]) == (False, done, 3)
        assert len(pd.read_parquet(out / "records.parquet")) == done
        assert len(pd.read_csv(out / "records.csv")) == done
        assert not (out / "ecdf.png").exists()  # no report that could pass for the study's results
    code, _, printed = _run_out(argv, capsys)
    assert code == 0
    assert "3 runs (1 computed now, 2 stored" in printed
    meta = json.loads((out / "study.json").read_text())
    assert (meta["complete"], meta["records"]) == (True, 3)
    resumed = pd.read_parquet(out / "records.parquet")
    fresh = run_study(str(path), None, scheduler="serial", progress=False).records
    assert resumed.run_id.is_unique
    pd.testing.assert_frame_equal(resumed.drop(columns=["wall_time_s"]), fresh.drop(columns=["wall_time_s"]))
    assert (out / "ecdf.png").stat().st_size > 0


def test_records_without_their_description_are_not_reused(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(STUDY.replace("samples = 3", "samples = 1"))
    run_study(str(path), tmp_path / "out", scheduler="serial", progress=False)
    RecordStore(tmp_path / "out").description.unlink()  # as if interrupted before study.json was written
    with pytest.raises(StudyMismatchError, match=r"study\.json"):
        run_study(str(path), tmp_path / "out", scheduler="serial", progress=False)
    assert isinstance(StudyMismatchError(tmp_path, ["x"]), mm_dyn.MmDynError)
