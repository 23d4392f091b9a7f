"""C-level prints on fd 2: captured for our own error lines, never lost, never a crash."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from executor.hand.model import load_hand
from executor.native_output import captured_stderr, silenced
from fcgrasp.errors import InputError


def test_lines_written_to_fd_2_are_captured_not_shown(capfd):
    with captured_stderr() as printed:
        os.write(2, b"Error:   something a C++ library said\n   at line 3\n")
    assert printed == ["Error:   something a C++ library said", "   at line 3"]
    assert capfd.readouterr().err == ""


def test_silenced_discards_python_and_c_level_prints(capfd):
    # OSQP prints through PySys_WriteStdout (sys.stdout), PyBullet through fd 1.
    with silenced():
        print("through sys.stdout")
        sys.stderr.write("through sys.stderr\n")
        os.write(1, b"through fd 1\n")
        os.write(2, b"through fd 2\n")
    print("after")
    assert capfd.readouterr() == ("after\n", "")


def test_an_unexpected_error_keeps_the_librarys_words(capfd):
    with pytest.raises(TypeError), captured_stderr():
        os.write(2, b"Error:   the reason of the failure\n")
        raise TypeError("not one of the errors the caller expects")
    assert "Error:   the reason of the failure" in capfd.readouterr().err


def test_the_hand_loads_with_stderr_closed():
    # sys.stderr is None and fd 2 is closed: the capture's flush raised AttributeError.
    code = "from executor.hand.model import load_hand; load_hand(); print('loaded')"
    done = subprocess.run(
        [sys.executable, "-c", code], stderr=subprocess.DEVNULL, capture_output=False,
        stdout=subprocess.PIPE, text=True, check=False, close_fds=True,
        preexec_fn=lambda: os.close(2),
    )  # fmt: skip
    assert done.returncode == 0 and done.stdout == "loaded\n"


def test_a_urdf_with_a_missing_mesh_says_which(tmp_path):
    # urdfdom prints nothing here; the reason is in Pinocchio's exception text.
    robot = tmp_path / "hand.urdf"
    robot.write_text(
        '<robot name="x"><link name="a"><collision><geometry>'
        '<mesh filename="/nonexistent/thing.stl"/></geometry></collision></link></robot>'
    )
    with pytest.raises(InputError, match=r"\(Could not load resource /nonexistent/thing.stl\)$"):
        load_hand(robot)
