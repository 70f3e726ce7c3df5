"""The book's kernels talk to the build over CurveZMQ (no "running over TCP without
encryption" warning per page, as the build log had ten times)."""

import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "book" / "_ext"))
import somabook_sphinx  # noqa: E402


def test_the_books_kernels_start_with_transport_encryption(capfd):
    zmq = pytest.importorskip("zmq")
    if not zmq.has("curve"):
        pytest.skip("pyzmq without CurveZMQ")
    from jupyter_client.manager import KernelManager

    before = KernelManager.transport_encryption.default_value
    try:
        somabook_sphinx._encrypted_kernels()
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("print(6 * 7)")])
        NotebookClient(nb, timeout=120).execute()
    finally:
        KernelManager.transport_encryption.default_value = before
    assert nb.cells[0].outputs[0]["text"] == "42\n"
    assert "without encryption" not in capfd.readouterr().err
