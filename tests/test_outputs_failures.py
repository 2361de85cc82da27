"""The safe outputs' commit, roll-back and clean-up paths, each driven by an injected failure.

Written against the survivors of a mutation run of ``thunnus/outputs.py`` (docs/testing.md): a rename
or removal that fails at a chosen point, a folder that cannot be removed, a file that arrives while the
command runs, a hard link to an input. The reference is always what was on disk before (byte for byte),
the documented permissions (``0o666`` / ``0o777`` less the umask) and the manifest against the files
actually written.
"""

from __future__ import annotations

import errno
import json
import os
import stat
import threading
from datetime import UTC, datetime
from pathlib import Path

import pytest

import thunnus
import thunnus.outputs as outputs
from thunnus.errors import OutputError
from thunnus.io import MANIFEST_NAME, atomic_output_dir, atomic_output_file, atomic_output_files, read_manifest


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every entry under ``folder`` (hidden names included) and its bytes; links by their target."""
    found = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs:
            p = os.path.join(root, name)
            found[os.path.relpath(p, folder) + "/"] = os.readlink(p).encode() if os.path.islink(p) else b""
        for name in files:
            p = os.path.join(root, name)
            found[os.path.relpath(p, folder)] = os.readlink(p).encode() if os.path.islink(p) else Path(p).read_bytes()
    return found


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def _fail_once(monkeypatch, name: str, when, error=None):
    """Make ``os.<name>`` raise ``error`` (EIO) on the first call for which ``when(args)`` is true."""
    real = getattr(os, name)
    state = {"failed": 0, "calls": []}

    def patched(*args, **kwargs):
        state["calls"].append(args)
        if not state["failed"] and when(args):
            state["failed"] += 1
            raise error if error is not None else OSError(errno.EIO, "Input/output error")
        return real(*args, **kwargs)

    monkeypatch.setattr(outputs.os, name, patched)
    return state


# ------------------------------------------------------------------------------------------------
# several files: the roll-back
# ------------------------------------------------------------------------------------------------
def test_failed_move_removes_the_new_files_already_moved_and_restores_the_old(tmp_path, monkeypatch):
    """a.bin replaced (old kept aside), b.bin new, c.bin's move fails: a is restored, b removed."""
    a, b, c = tmp_path / "a.bin", tmp_path / "b.bin", tmp_path / "c.bin"
    a.write_bytes(b"old a")
    before = snapshot(tmp_path)
    _fail_once(monkeypatch, "rename", lambda args: Path(args[1]) == c)
    with pytest.raises(OutputError, match=rf"^{c}: cannot move the output into place: Input/output error$"):
        with atomic_output_files([a, b, c], overwrite=True) as staged:
            for p in staged:
                p.write_bytes(b"new " + p.name.encode())
    assert snapshot(tmp_path) == before


def test_a_removal_failing_during_the_roll_back_still_restores_the_rest(tmp_path, monkeypatch):
    """The new b.bin cannot be removed during the roll-back: a.bin is still restored, one OutputError."""
    a, b, c = tmp_path / "a.bin", tmp_path / "b.bin", tmp_path / "c.bin"
    a.write_bytes(b"old a")
    _fail_once(monkeypatch, "rename", lambda args: Path(args[1]) == c)
    _fail_once(monkeypatch, "unlink", lambda args: Path(args[0]) == b)
    with pytest.raises(OutputError, match=f"{c}: cannot move the output into place"):
        with atomic_output_files([a, b, c], overwrite=True) as staged:
            for p in staged:
                p.write_bytes(b"new " + p.name.encode())
    assert a.read_bytes() == b"old a"
    assert sorted(os.listdir(tmp_path)) == ["a.bin", "b.bin"]  # only the file that could not be removed


def test_ctrl_c_during_the_moves_rolls_back_and_stays_a_keyboard_interrupt(tmp_path, monkeypatch):
    a, b = tmp_path / "a.bin", tmp_path / "b.bin"
    a.write_bytes(b"old a")
    b.write_bytes(b"old b")
    before = snapshot(tmp_path)
    _fail_once(monkeypatch, "rename", lambda args: Path(args[1]) == b, KeyboardInterrupt())
    with pytest.raises(KeyboardInterrupt):
        with atomic_output_files([a, b], overwrite=True) as staged:
            for p in staged:
                p.write_bytes(b"new")
    assert snapshot(tmp_path) == before


def test_a_previous_version_that_cannot_be_deleted_does_not_fail_the_output(tmp_path, monkeypatch):
    target = tmp_path / "video.avi"
    target.write_bytes(b"old")
    state = _fail_once(monkeypatch, "unlink", lambda args: str(args[0]).endswith(".video.avi.previous"))
    with atomic_output_file(target, overwrite=True) as staged:
        staged.write_bytes(b"new")
    assert state["failed"] == 1  # the failure was injected, and swallowed
    assert target.read_bytes() == b"new" and os.listdir(tmp_path) == ["video.avi"]  # removed with the staging


def test_a_folder_left_in_the_staging_does_not_hide_the_files_after_it(tmp_path):
    target = tmp_path / "z.bin"
    with atomic_output_file(target) as staged:
        (staged.parent / "a-scratch").mkdir()  # a writer's scratch folder, sorted before the output
        staged.write_bytes(b"data")
    assert target.read_bytes() == b"data" and os.listdir(tmp_path) == ["z.bin"]


def test_an_undeclared_json_beside_a_declared_csv_is_refused(tmp_path):
    with pytest.raises(OutputError, match=r"other.json: written by the command but not declared as an output$"):
        with atomic_output_file(tmp_path / "t.csv") as staged:
            staged.write_text("t_s\n0\n")
            (staged.parent / "other.json").write_text("{}")
    assert os.listdir(tmp_path) == []


def test_the_metadata_json_of_a_declared_csv_moves_with_it(tmp_path):
    with atomic_output_file(tmp_path / "t.csv") as staged:
        staged.write_text("t_s\n0\n")
        (staged.parent / "t.json").write_text('{"table": "t.csv"}')
    assert sorted(os.listdir(tmp_path)) == ["t.csv", "t.json"]


def test_output_turned_into_a_hard_link_of_the_input_while_running_is_refused(tmp_path):
    source = tmp_path / "in.txt"
    source.write_text("input")
    target = tmp_path / "out.txt"
    with pytest.raises(OutputError, match="is an input of this command"):
        with atomic_output_file(target, inputs=[source], overwrite=True) as staged:
            staged.write_text("new")
            os.link(source, target)  # the target now is the input
    assert source.read_text() == "input" and sorted(os.listdir(tmp_path)) == ["in.txt", "out.txt"]
    assert os.path.samefile(source, target)


def test_a_hard_link_of_the_input_is_refused_as_output(tmp_path):
    source = tmp_path / "in.txt"
    source.write_text("input")
    os.link(source, tmp_path / "alias.txt")
    with pytest.raises(OutputError, match="alias.txt: is an input of this command"):
        with atomic_output_file(tmp_path / "alias.txt", inputs=[tmp_path / "missing.toml", source], overwrite=True):
            pass


def test_an_input_that_does_not_exist_does_not_stop_an_overwrite(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with atomic_output_file(target, inputs=[tmp_path / "missing.toml"], overwrite=True) as staged:
        staged.write_text("new")
    assert target.read_text() == "new"


def test_file_outputs_get_the_usual_permissions_whatever_the_writer_made(tmp_path, umask_022):
    target = tmp_path / "secret-looking.bin"
    with atomic_output_file(target) as staged:
        fd = os.open(staged, os.O_WRONLY | os.O_CREAT, 0o600)  # as mkstemp or a video writer would
        os.write(fd, b"x")
        os.close(fd)
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o644


def test_output_files_in_two_folders_move_together(tmp_path):
    a, b = tmp_path / "one" / "a.bin", tmp_path / "two" / "deeper" / "b.bin"
    with atomic_output_files([a, b]) as (sa, sb):
        assert sa.parent != sb.parent and sa.parent.parent == a.parent and sb.parent.parent == b.parent
        sa.write_bytes(b"a")
        sb.write_bytes(b"b")
    assert a.read_bytes() == b"a" and b.read_bytes() == b"b"
    assert os.listdir(tmp_path / "one") == ["a.bin"] and os.listdir(tmp_path / "two" / "deeper") == ["b.bin"]


def test_failure_with_files_in_new_folders_removes_only_the_folders_it_made(tmp_path):
    (tmp_path / "one").mkdir()
    a, b = tmp_path / "one" / "a.bin", tmp_path / "two" / "deeper" / "b.bin"
    with pytest.raises(RuntimeError, match="boom"):
        with atomic_output_files([a, b]) as (sa, sb):
            sa.write_bytes(b"a")
            raise RuntimeError("boom")
    assert sorted(os.listdir(tmp_path)) == ["one"] and os.listdir(tmp_path / "one") == []


def test_failure_keeps_a_created_folder_that_received_a_users_file(tmp_path):
    out = tmp_path / "a" / "b" / "out"
    with pytest.raises(RuntimeError, match="boom"):
        with atomic_output_dir(out, command="test") as staging:
            (staging / "x.txt").write_text("new")
            (tmp_path / "a" / "mine.txt").write_text("arrived meanwhile")  # 'a' is no longer empty
            raise RuntimeError("boom")
    assert snapshot(tmp_path) == {"a/": b"", "a/mine.txt": b"arrived meanwhile"}


def test_options_name_the_refused_output_in_the_message(tmp_path):
    (tmp_path / "v.avi").write_bytes(b"old")
    with pytest.raises(OutputError, match=r"v.avi: exists; choose another --video or pass --overwrite"):
        with atomic_output_files([tmp_path / "t.csv", tmp_path / "v.avi"], options=["--truth", "--video"]):
            pass
    with pytest.raises(OutputError, match=r"t.csv: named twice as an output \(--again\)"):
        with atomic_output_files([tmp_path / "t.csv", tmp_path / "t.csv"], options=["--truth", "--again"]):
            pass
    (tmp_path / "t.json").write_text("{}")
    with pytest.raises(OutputError, match=r"t.json: exists; choose another --truth or pass --overwrite"):
        with atomic_output_files([tmp_path / "t.csv"], options=["--truth"]):
            pass
    assert sorted(os.listdir(tmp_path)) == ["t.json", "v.avi"]
