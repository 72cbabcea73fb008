"""fmt keeps what the path is: a symlink stays a link to the formatted target, hard links
stay linked, owner and mode are kept; a FIFO or device is refused without blocking; a
directory or file it cannot write, or a file that changes while fmt works on it, is a
one-line refusal (exit 1) with the file unchanged."""
from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from conftest import ROOT
from primdsl import api

UGLY = "task t\nfinger   f1\nstate A { Press1( f1 ) }\n"


def _ugly(path: Path) -> Path:
    path.write_text(UGLY)
    return path


def _formatted() -> str:
    return api.format_task_text(api.loads(UGLY).task)


def test_a_symlink_keeps_being_a_link_to_its_formatted_target(cli, tmp_path):
    target = _ugly(tmp_path / "real.prim")
    link = tmp_path / "link.prim"
    link.symlink_to(target.name)
    code, out, _ = cli("fmt", str(link))
    assert code == 0 and "formatted" in out
    assert link.is_symlink() and os.readlink(link) == "real.prim"
    assert target.read_text() != UGLY and api.loads(target.read_text()).task == api.loads(UGLY).task
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.prim", "real.prim"]


def test_a_symlink_into_another_directory_writes_the_temporary_file_there(cli, tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    target = _ugly(tmp_path / "b" / "real.prim")
    link = tmp_path / "a" / "link.prim"
    link.symlink_to(target)
    assert cli("fmt", str(link))[0] == 0
    assert link.is_symlink() and target.read_text() != UGLY
    assert [p.name for p in (tmp_path / "b").iterdir()] == ["real.prim"]


def test_hard_links_stay_one_file(cli, tmp_path):
    first = _ugly(tmp_path / "one.prim")
    second = tmp_path / "two.prim"
    os.link(first, second)
    os.chmod(first, 0o640)
    code, _, _ = cli("fmt", str(second))
    assert code == 0
    assert os.path.samefile(first, second) and first.stat().st_nlink == 2
    assert first.read_text() == second.read_text() != UGLY
    assert stat.S_IMODE(first.stat().st_mode) == 0o640


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="needs root to give a file away")
def test_the_owner_is_kept(cli, tmp_path):
    f = _ugly(tmp_path / "t.prim")
    os.chown(f, 12345, 23456)
    os.chmod(f, 0o2640)  # set-group-id survives the chown fmt does
    assert cli("fmt", str(f))[0] == 0
    st = f.stat()
    assert (st.st_uid, st.st_gid) == (12345, 23456) and stat.S_IMODE(st.st_mode) == 0o2640
    assert f.read_text() != UGLY


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
@pytest.mark.parametrize("check", [False, True])
def test_a_fifo_is_refused_without_blocking(tmp_path, check):
    fifo = tmp_path / "t.prim"
    os.mkfifo(fifo)
    args = [sys.executable, "-m", "primdsl", "fmt", *(["--check"] if check else []), str(fifo)]
    done = subprocess.run(args, capture_output=True, text=True, timeout=30)  # a blocked fmt fails here
    assert done.returncode == 1 and done.stderr.strip() == f"{fifo}: not formatted: {fifo}: is a FIFO, not a regular file"
    assert stat.S_ISFIFO(fifo.lstat().st_mode)


@pytest.mark.skipif(not os.path.exists("/dev/null"), reason="no /dev/null")
def test_a_device_is_refused(cli):
    code, _, err = cli("fmt", "/dev/null")
    assert code == 1 and err.strip() == "/dev/null: not formatted: /dev/null: is a character device, not a regular file"


def test_a_directory_is_refused(cli, tmp_path):
    code, _, err = cli("fmt", str(tmp_path))
    assert code == 1 and "is a directory" in err and len(err.strip().splitlines()) == 1


def test_a_plain_file_is_still_replaced_atomically(cli, tmp_path):
    f = _ugly(tmp_path / "t.prim")
    inode = f.stat().st_ino
    assert cli("fmt", str(f))[0] == 0
    assert f.stat().st_ino != inode and f.read_text() == _formatted()


def test_a_file_changed_while_being_formatted_is_refused(cli, tmp_path, monkeypatch):
    """Another program writes the file after fmt read it: fmt refuses and keeps its text."""
    import primdsl.formatter as formatter

    f = _ugly(tmp_path / "t.prim")
    real = formatter.format_task

    def meanwhile(*a, **kw):
        with open(f, "a") as fh:
            fh.write("# a line another editor added\n")
        return real(*a, **kw)

    monkeypatch.setattr(formatter, "format_task", meanwhile)
    code, _, err = cli("fmt", str(f))
    assert code == 1 and "changed while it was being formatted" in err and len(err.strip().splitlines()) == 1
    assert f.read_text() == UGLY + "# a line another editor added\n"
    assert [p.name for p in tmp_path.iterdir()] == ["t.prim"]


def test_a_temporary_file_that_cannot_be_made_is_a_refusal(cli, tmp_path, monkeypatch):
    import tempfile as tf

    f = _ugly(tmp_path / "t.prim")

    def denied(*a, **kw):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tf, "mkstemp", denied)
    code, _, err = cli("fmt", str(f))
    assert code == 1 and err.strip() == f"{f}: not formatted: cannot write a temporary file in {tmp_path}: Permission denied"
    assert f.read_text() == UGLY


def _as_nobody() -> dict | None:
    """subprocess arguments that run as an unprivileged user (when we are root), else {};
    None when that user cannot run this Python (it lives in root's home, say)."""
    if not (hasattr(os, "geteuid") and os.geteuid() == 0):
        return {}
    kw = {"user": 65534, "group": 65534, "extra_groups": []}
    try:
        subprocess.run([sys.executable, "-c", "import primdsl"], cwd="/", capture_output=True, timeout=60, check=True, **kw)
    except (OSError, subprocess.CalledProcessError):
        return None
    return kw


@pytest.mark.skipif(not hasattr(os, "geteuid"), reason="POSIX permissions")
@pytest.mark.parametrize("what", ["directory", "file"])
def test_a_directory_or_file_it_cannot_write_is_one_line(what):
    """Real permissions: a user who can read the file but not write the directory (or
    the file) gets one line and exit 1, not an internal error; the file is unchanged."""
    nobody = _as_nobody()
    if nobody is None:
        pytest.skip("no unprivileged user can run this Python")
    base = Path(tempfile.mkdtemp(prefix="primdsl-fmt-"))
    try:
        os.chmod(base, 0o755)
        d = base / "d"
        d.mkdir()
        f = _ugly(d / "t.prim")
        if what == "directory":
            os.chmod(f, 0o666)
            os.chmod(d, 0o555)
        else:
            os.chmod(f, 0o444)
            os.chmod(d, 0o777)
        env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1", "HOME": str(base)}
        done = subprocess.run([sys.executable, "-m", "primdsl", "fmt", str(f)], capture_output=True, text=True,
                              timeout=60, cwd=ROOT, env=env, **nobody)
        assert done.returncode == 1, done.stderr
        assert "internal error" not in done.stderr and len(done.stderr.strip().splitlines()) == 1
        assert ("cannot write a temporary file" if what == "directory" else "cannot write it") in done.stderr
        assert f.read_text() == UGLY and sorted(p.name for p in d.iterdir()) == ["t.prim"]
    finally:
        os.chmod(base / "d", 0o755)
        shutil.rmtree(base)


def test_fmt_check_never_writes(tmp_path):
    f = _ugly(tmp_path / "t.prim")
    os.chmod(f, 0o444)
    res = api.format_file(f, check_only=True)
    assert res.changed and res.refused is None and f.read_text() == UGLY


def test_a_file_it_may_not_write_is_a_refusal(cli, tmp_path, monkeypatch):
    """(As root every file is writable: the permission test is simulated here.)"""
    f = _ugly(tmp_path / "t.prim")
    monkeypatch.setattr(os, "access", lambda path, mode, **kw: mode != os.W_OK)
    code, _, err = cli("fmt", str(f))
    assert code == 1 and err.strip() == f"{f}: not formatted: cannot write it: permission denied"
    assert f.read_text() == UGLY
