"""Every input bounded, every output whole: the command line given devices, directories,
huge files, standard input, numbers out of range and a disk that fills up. Each ends
with exit code 2 and one line naming the problem, never a traceback, an exhausted
memory or a half-written file."""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from somabot.cli import main
from somabot.errors import InputError
from somabot.files import MAX_INPUT_BYTES, read_user_text, write_atomic

SOMABOT = str(Path(sys.executable).with_name("somabot"))


def refused(capsys, *argv: str) -> str:
    """The one stderr line of a command that must exit 2."""
    try:
        code = main(list(argv))
    except SystemExit as exc:  # an argument refused by the parser, before any work
        code = exc.code
    assert code == 2, argv
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("somabot: error: "), captured.err
    assert "Traceback" not in captured.err
    return lines[0]


@pytest.mark.parametrize("argv, said", [
    (("run", "/dev/zero"), "/dev/zero: the program is longer than"),
    (("run", "ab", "--scene", "/dev/zero"), "/dev/zero: the scene is longer than"),
    (("solve", "/dev/zero"), "/dev/zero: the figure file is longer than"),
    (("order", "/dev/zero"), "/dev/zero: the figure file is longer than"),
    (("run", "/tmp"), "/tmp: is a directory"),
    (("solve", "/tmp"), "/tmp: is a directory"),
    (("plan", "cube", "--program", "/dev/full"), "/dev/full is not a regular file"),
    (("run", "ab", "--perturb", "nan", "3"), "perturbation's shift must be a number"),
    (("run", "ab", "--perturb", "2", "inf"), "perturbation's turn must be a number"),
    (("run", "ab", "--perturb", "1e6", "3"), "0..50 mm, got 1000000.0"),
    (("run", "ab", "--perturb", "1", "1", "--seed", "-1"), "seed must be a whole number"),
    (("simulate", "cube", "--seed", "-1"), "seed must be a whole number"),
    (("route", "1", "17", "--cost-quarter-turn", "1e308"), "cost quarter_turn must be"),
    (("solve", "eiffel", "--all"), "figure 'eiffel' has no solution"),
    (("run", "/dev/null"), "the program has no commands"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, said):
    assert said in refused(capsys, *argv)


def test_a_file_longer_than_the_limit_is_refused_unread(tmp_path):
    big = tmp_path / "big.prog"
    with open(big, "wb") as f:
        f.truncate(50 * MAX_INPUT_BYTES)  # sparse: 50 MB that cost no disk
    with pytest.raises(InputError, match="longer than"):
        read_user_text(big, "program")


def test_a_huge_figure_is_refused_at_once(tmp_path, capsys):
    """A 4 MB figure file (a million cells) used to take half a minute to refuse."""
    figure = tmp_path / "huge.txt"
    figure.write_text(("#" * 1000 + "\n") * 4000)
    assert "the figure file is longer than" in refused(capsys, "solve", str(figure))


@pytest.mark.parametrize("where", [[5000, 0, 10], [300, 900, 10], [300, 0, 1e308],
                                   [-1e308, 0, 10]])
def test_a_scene_part_off_the_table_is_refused(tmp_path, capsys, where):
    scene = tmp_path / "far.json"
    scene.write_text(json.dumps({"parts": [{"name": "cube", "position": where}]}))
    line = refused(capsys, "run", "ab", "--scene", str(scene))
    assert "off the table" in line or "above the table" in line, line


def test_standard_input_is_a_file_named_dash():
    proc = subprocess.run([SOMABOT, "solve", "-", "--json"], input="###\n", text=True,
                          capture_output=True, timeout=120)
    assert proc.returncode == 2 and "stdin: a Soma figure has 27 cells" in proc.stderr
    program = Path(__file__).resolve().parents[2] / "lib/somabot/data/programs/ab.prog"
    proc = subprocess.run([SOMABOT, "run", "-", "--json"], input=program.read_text(),
                          text=True, capture_output=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["ok"] is True


def test_a_write_that_fails_leaves_the_old_file_whole(tmp_path):
    old = tmp_path / "out.html"
    old.write_text("the old report\n")
    with pytest.raises(InputError, match="out.html: could not write it"):
        _fails_like_a_full_disk(old)
    assert old.read_text() == "the old report\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.html"]  # no temporary left


def _fails_like_a_full_disk(path: Path) -> None:
    """write_atomic with the process's file size limit at 1 kB (EFBIG: the write fails
    partway, as on a full disk)."""
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    before = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (1024, hard))
    try:
        write_atomic(path, "x" * 100_000)
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        signal.signal(signal.SIGXFSZ, before)


def test_the_command_line_on_a_full_disk_names_the_file(tmp_path):
    """``run --html`` with writes failing after 64 kB: the run's results printed, then
    one line naming the file, exit 2, no truncated report."""
    out = tmp_path / "replay.html"
    # The limit is set by a small program that then becomes somabot (exec), not by a
    # preexec_fn: Python code run between fork and exec in this threaded process can
    # deadlock on a lock another thread held at the fork (it did once, for 600 s).
    limited = ("import os, resource, signal, sys\n"
               "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
               "resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 16, resource.RLIM_INFINITY))\n"
               "os.execv(sys.argv[1], sys.argv[1:])\n")
    proc = subprocess.run([sys.executable, "-c", limited, SOMABOT, "run", "ab", "--html",
                           str(out)], capture_output=True, text=True, timeout=600,
                          env=dict(os.environ, MUJOCO_GL="egl"))
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    lines = proc.stderr.strip().splitlines()
    assert lines and f"{out}: could not write it" in lines[-1], proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr
    assert "program " in proc.stdout and ": ok" in proc.stdout, proc.stdout
    assert list(tmp_path.iterdir()) == []
