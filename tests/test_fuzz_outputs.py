"""Fuzz: ``--out`` and the output folder: checked before the run, written atomically as one
set, never through a symlink, never mixed with another run's files.

A bad ``--out`` must be refused with one error line before the first step (the check is made
before the scenario's robot is even assembled: an impossible run of 10^4 s would otherwise
take hours, so each of these cases finishing within its time limit shows that no step ran).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
from pathlib import Path

import pytest
from fuzz import (
    Running,
    assert_no_traceback,
    assert_user_error,
    check_outputs,
    run,
    short_run_args,
    write_case1,
)

# a run that would last hours: a refusal within the time limit comes before the first step
LONG = ["--duration", "9000", "--quiet"]


def _out_case(tmp_path: Path, out: str, *fragments: str) -> str:
    proc = run("run", str(write_case1(tmp_path)), "--out", out, *LONG, cwd=tmp_path, timeout=60)
    return assert_user_error(proc, "--out", *fragments)


def test_out_is_an_existing_file(tmp_path: Path) -> None:
    (tmp_path / "afile").write_text("mine\n")
    _out_case(tmp_path, "afile", "exists and is not a folder")
    assert (tmp_path / "afile").read_text() == "mine\n"


def test_out_below_a_file(tmp_path: Path) -> None:
    (tmp_path / "afile").write_text("mine\n")
    _out_case(tmp_path, "afile/sub", "is a file, not a folder")


def test_out_is_a_dangling_symlink(tmp_path: Path) -> None:
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    _out_case(tmp_path, "link", "symlink to nothing")
    assert not (tmp_path / "nowhere").exists()


def test_out_below_a_dangling_symlink(tmp_path: Path) -> None:
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    _out_case(tmp_path, "link/sub", "cannot create the folder")
    assert not (tmp_path / "nowhere").exists()


@pytest.mark.parametrize("out", ["/proc/vffnull-out", "/proc/self/fd/out", "/sys/vffnull"])
def test_out_under_a_pseudo_filesystem(tmp_path: Path, out: str) -> None:
    _out_case(tmp_path, out, "holds no files")


def test_out_name_too_long(tmp_path: Path) -> None:
    _out_case(tmp_path, "n" * 300, "too long")


def test_out_with_a_long_part_in_the_middle(tmp_path: Path) -> None:
    _out_case(tmp_path, f"a/{'n' * 300}/b", "too long")
    assert not (tmp_path / "a").exists(), "a folder made for the refused output stayed"


def test_out_is_empty(tmp_path: Path) -> None:
    _out_case(tmp_path, "", "empty")


def test_out_is_dev_null(tmp_path: Path) -> None:
    _out_case(tmp_path, "/dev/null", "not a folder")


def test_out_is_not_writable(tmp_path: Path) -> None:
    folder = tmp_path / "locked"
    folder.mkdir()
    if os.geteuid() == 0:  # root ignores the mode bits: make the folder immutable instead
        chattr = shutil.which("chattr")
        if chattr is None or subprocess.run([chattr, "+i", str(folder)], check=False).returncode:
            pytest.skip("running as root without chattr +i: no folder is unwritable")
    else:
        folder.chmod(0o555)
    try:
        _out_case(tmp_path, "locked", "cannot write into the folder")
        _out_case(tmp_path, "locked/sub", "cannot create the folder")
    finally:
        if os.geteuid() == 0:
            subprocess.run(["chattr", "-i", str(folder)], check=False)
        folder.chmod(0o755)
    assert not any(folder.iterdir())


def test_out_holds_a_summary_vffnull_did_not_write(tmp_path: Path) -> None:
    folder = tmp_path / "theirs"
    folder.mkdir()
    (folder / "summary.json").write_text("{not json")
    _out_case(tmp_path, "theirs", "did not write")
    assert (folder / "summary.json").read_text() == "{not json"


def test_out_has_a_file_named_figures(tmp_path: Path) -> None:
    folder = tmp_path / "o"
    folder.mkdir()
    (folder / "figures").write_text("mine\n")
    _out_case(tmp_path, "o", "figures")


def test_out_error_line_escapes_control_characters(tmp_path: Path) -> None:
    (tmp_path / "f\x1b[2J").write_text("x")
    line = _out_case(tmp_path, "f\x1b[2J/sub")
    assert "\\x1b" in line


# ---- sets: one at a time, complete, never mixed -----------------------------------------


def _run_ok(tmp_path: Path, out: str, *extra: str, duration: str = "0.3") -> dict:
    proc = run(
        "run", str(write_case1(tmp_path)), "--out", out, "--quiet", "--duration", duration,
        *extra, cwd=tmp_path,
    )  # fmt: skip
    assert_no_traceback(proc)
    assert proc.returncode == 0, proc.stderr
    summary = check_outputs(tmp_path / out)
    assert summary is not None
    return summary


def test_symlinks_in_the_folder_are_replaced_not_followed(tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    (outside / "figs").mkdir(parents=True)
    for name in ("s.json", "t.npz", "r.html", "figs/summary.png"):
        (outside / name).write_text("keep\n")
    folder = tmp_path / "o"
    folder.mkdir()
    (folder / "summary.json").symlink_to(outside / "s.json")
    (folder / "timeseries.npz").symlink_to(outside / "t.npz")
    (folder / "replay.html").symlink_to(outside / "r.html")
    (folder / "figures").symlink_to(outside / "figs")
    _run_ok(tmp_path, "o")
    for name in ("s.json", "t.npz", "r.html", "figs/summary.png"):
        assert (outside / name).read_text() == "keep\n", name
    assert sorted(p.name for p in outside.rglob("*")) == [
        "figs",
        "r.html",
        "s.json",
        "summary.png",
        "t.npz",
    ]
    assert not (folder / "figures").is_symlink()


def test_second_run_leaves_nothing_of_the_first(tmp_path: Path) -> None:
    first = _run_ok(tmp_path, "o")
    assert set(first["files"]) >= {"replay.html", "figures/task_x.png"}
    (tmp_path / "o" / "notes.txt").write_text("mine\n")  # not part of a set: kept
    second = _run_ok(tmp_path, "o", "--no-replay", "--no-plots")
    assert second["files"] == ["summary.json", "timeseries.npz"]
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == [
        "notes.txt",
        "summary.json",
        "timeseries.npz",
    ]


def test_second_run_of_another_robot_replaces_the_figures(tmp_path: Path) -> None:
    _run_ok(tmp_path, "o")
    proc = run(
        "run", str(Path(__file__).resolve().parents[1] / "scenarios" / "panda_sphere.toml"),
        "--out", "o", "--quiet", "--duration", "0.2", "--no-replay", cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    summary = check_outputs(tmp_path / "o")
    assert summary is not None and summary["robot"] != "planar_4dof"
    assert "figures/task_z.png" in set(summary["files"])


def test_previous_set_of_an_older_version_is_removed(tmp_path: Path) -> None:
    folder = tmp_path / "o"
    (folder / "figures").mkdir(parents=True)
    (folder / "figures" / "old.png").write_bytes(b"png")
    (folder / "replay.html").write_text("<html></html>")
    old = {
        "status": "ok",
        "versions": {"vffnull": "0.1.0"},  # (an older version: no manifest)
        "files": ["summary.json", "figures/old.png", "replay.html"],
    }
    (folder / "summary.json").write_text(json.dumps(old))
    _run_ok(tmp_path, "o", "--no-replay", "--no-plots")
    assert not (folder / "figures").exists() and not (folder / "replay.html").exists()


def test_previous_summary_cannot_reach_outside_the_folder(tmp_path: Path) -> None:
    (tmp_path / "precious.txt").write_text("keep\n")
    folder = tmp_path / "o"
    folder.mkdir()
    listed = ["summary.json", "../precious.txt", "/etc/hosts"]
    old = {"status": "ok", "versions": {"vffnull": "0.1.0"}, "files": listed}
    (folder / "summary.json").write_text(json.dumps(old))
    _run_ok(tmp_path, "o", "--no-replay", "--no-plots")
    assert (tmp_path / "precious.txt").read_text() == "keep\n"
    assert Path("/etc/hosts").exists()


def test_stale_temporary_files_are_removed(tmp_path: Path) -> None:
    folder = tmp_path / "o"
    folder.mkdir()
    (folder / ".timeseries.npz.abc123.tmp").write_bytes(b"half")
    _run_ok(tmp_path, "o", "--no-replay", "--no-plots")  # check_outputs: no temp file left


def test_one_run_at_a_time_into_a_folder(tmp_path: Path) -> None:
    scenario = write_case1(tmp_path)
    first = Running("run", str(scenario), "--out", "o", "--duration", "60", cwd=tmp_path)
    try:
        first.wait_until(lambda: "%" in first.stderr)  # the progress bar: it is simulating
        proc = run("run", str(scenario), "--out", "o", *short_run_args(), cwd=tmp_path)
        assert_user_error(proc, "another vffnull run")
    finally:
        first.signal(signal.SIGINT)
        code, _, err = first.finish()
    assert code == 130, err
    summary = check_outputs(tmp_path / "o")
    assert summary is not None and summary["status"] == "interrupted"


def test_summary_is_strict_json_with_nulls(tmp_path: Path) -> None:
    """No obstacle and a run shorter than settle_time: the figures that do not exist are null."""
    proc = run(
        "run", str(write_case1(tmp_path)), "--out", "o", "--set", "obstacles=[]",
        *short_run_args(duration="0.5"), cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    summary = check_outputs(tmp_path / "o")
    assert summary is not None
    assert summary["min_clearance_m"] is None
    assert summary["max_tracking_error_after_settle_m"] is None
    assert set(summary["min_clearance_per_link_m"].values()) == {None}
    assert summary["final_tracking_error_m"] is not None


# ---- the writer itself (in process) -------------------------------------------------------


def test_write_atomic_leaves_the_old_file_on_failure(tmp_path: Path) -> None:
    from vffnull.viz.files import write_atomic

    dest = tmp_path / "a.npz"
    dest.write_text("old")

    def boom(f: object) -> None:
        f.write(b"half")  # type: ignore[attr-defined]
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(dest, boom)
    assert dest.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.npz"]


def test_write_atomic_replaces_a_symlink_and_reports_size_and_hash(tmp_path: Path) -> None:
    import hashlib

    from vffnull.viz.files import write_atomic

    target = tmp_path / "target"
    target.write_text("keep")
    (tmp_path / "link").symlink_to(target)
    done = write_atomic(tmp_path / "link", "new text")
    assert target.read_text() == "keep" and not (tmp_path / "link").is_symlink()
    assert done.size == 8 and done.sha256 == hashlib.sha256(b"new text").hexdigest()
    assert (tmp_path / "link").stat().st_mode & 0o777 == 0o666 & ~_umask()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_abandon_removes_the_unfinished_set(tmp_path: Path) -> None:
    from vffnull.app.outputs import OutputFolder

    with OutputFolder(tmp_path / "o") as folder:
        folder.clear_previous()
        folder.write("timeseries.npz", b"x")
        folder.write("figures/a.png", b"y")
        folder.abandon()
        folder.remove_if_unused()
    assert not (tmp_path / "o").exists()


def test_listed_files_reads_a_summary() -> None:
    from vffnull.app.outputs import listed_files

    ours = {"status": "ok", "versions": {"vffnull": "0.2.0"}}
    files = ["summary.json", "a.png"]
    manifest = {"a.png": {"bytes": 1, "sha256": "00"}}
    assert listed_files({**ours, "files": files, "manifest": manifest}) == files
    assert listed_files({**ours, "files": files}) == files  # an older version: no manifest
    assert listed_files({**ours, "files": files, "manifest": {}}) is None  # a.png unlisted
    assert listed_files({"status": "passed", "files": files}) is None  # another tool's
    assert listed_files({"files": []}) is None
    assert listed_files([1, 2]) is None
    assert listed_files({**ours, "files": [3]}) is None


def test_a_summary_of_another_tool_is_refused_and_nothing_removed(tmp_path: Path) -> None:
    folder = tmp_path / "o"
    (folder / "results").mkdir(parents=True)
    (folder / "notes.md").write_text("mine\n")
    (folder / "results" / "data.csv").write_text("1,2\n")
    theirs = {"status": "passed", "files": ["summary.json", "results/data.csv", "notes.md"]}
    (folder / "summary.json").write_text(json.dumps(theirs))
    proc = run("run", str(write_case1(tmp_path)), "--out", "o", *short_run_args(), cwd=tmp_path)
    assert_user_error(proc, "summary.json that vffnull did not write")
    assert (folder / "notes.md").read_text() == "mine\n"
    assert (folder / "results" / "data.csv").read_text() == "1,2\n"


def test_a_file_of_the_previous_set_edited_since_is_kept(tmp_path: Path) -> None:
    _run_ok(tmp_path, "o", "--no-plots")
    replay = tmp_path / "o" / "replay.html"
    replay.write_text(replay.read_text() + "<!-- my notes -->\n")
    edited = replay.read_text()
    proc = run("run", str(write_case1(tmp_path)), "--out", "o", *short_run_args(), cwd=tmp_path)
    assert_user_error(proc, "replay.html changed since vffnull wrote it")
    assert replay.read_text() == edited
    assert (tmp_path / "o" / "summary.json").exists()  # the old set is left whole


def test_a_file_that_cannot_be_written_is_named_and_the_set_removed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """The disk fills up while replay.html is written: one error line naming it, exit 2, and
    no partial set (in process: the failure is injected into the atomic writer)."""
    import errno

    import vffnull.app.outputs as outputs
    from vffnull.app.cli import main

    real = outputs.write_atomic

    def full_disk(path: Path, content: object) -> object:
        if Path(path).name == "replay.html":
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(path, content)  # type: ignore[arg-type]

    monkeypatch.setattr(outputs, "write_atomic", full_disk)
    out = tmp_path / "o"
    code = main(["run", str(write_case1(tmp_path)), "--out", str(out), "--duration", "0.3",
                 "--quiet", "--no-plots"])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith("vffnull: error:"), err
    assert "replay.html" in err[0] and "no space left" in err[0]
    assert check_outputs(out) is None


def test_a_file_edited_during_the_run_is_kept_aside(tmp_path: Path) -> None:
    """The hashes are checked when the folder is opened; a file of the previous set edited
    after that (during the simulation) is renamed aside when the set is replaced, not lost."""
    from vffnull.app.outputs import OutputFolder

    _run_ok(tmp_path, "o", "--no-plots")
    replay = tmp_path / "o" / "replay.html"
    with OutputFolder(tmp_path / "o") as folder:
        replay.write_text(replay.read_text() + "<!-- edited meanwhile -->\n")
        edited = replay.read_text()
        folder.clear_previous()
        folder.write("timeseries.npz", b"new")
        folder.finish({"status": "ok", "versions": {"vffnull": "x"}})
    assert (tmp_path / "o" / "replay.html.edited").read_text() == edited
    assert not replay.exists()  # the new set had no replay


def test_a_previous_set_behind_a_symlinked_folder_is_not_read(tmp_path: Path) -> None:
    """A symlinked figures/ is replaced, never read or written through: its target's files,
    edited or not, neither block the folder nor get removed."""
    _run_ok(tmp_path, "o")
    keep = tmp_path / "keep"
    shutil.copytree(tmp_path / "o" / "figures", keep)
    png = sorted(keep.iterdir())[0]
    png.write_bytes(png.read_bytes() + b"edited")
    shutil.rmtree(tmp_path / "o" / "figures")
    (tmp_path / "o" / "figures").symlink_to(keep)
    _run_ok(tmp_path, "o", "--no-plots")
    assert png.read_bytes().endswith(b"edited")


SWEEP = Path(__file__).resolve().parent.parent / "scenarios" / "sweep_case1.toml"


@pytest.mark.parametrize("command", ["sweep", "survey"])
@pytest.mark.parametrize(
    ("out", "fragment"),
    [
        ("afile", "exists and is not a folder"),
        ("afile/sub", "is a file, not a folder"),
        ("link", "symlink to nothing"),
        ("/proc/vffnull-out", "holds no files"),
        ("n" * 300, "too long"),
        ("", "empty"),
    ],
)
def test_a_sweeps_and_a_surveys_bad_out_is_one_line(
    tmp_path: Path, command: str, out: str, fragment: str
) -> None:
    """As for a run: one error line, exit 2, no traceback, nothing written, and (the survey)
    before its runs, so that no row is lost."""
    (tmp_path / "afile").write_text("mine\n")
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    args = (
        ["sweep", str(SWEEP)]
        if command == "sweep"
        else ["survey", "--robots", "planar_4dof", "--duration", "0.05", "--quiet"]
    )
    proc = run(*args, "--out", out, cwd=tmp_path, timeout=120)
    assert_user_error(proc, "--out", fragment)
    assert (tmp_path / "afile").read_text() == "mine\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "link"]
