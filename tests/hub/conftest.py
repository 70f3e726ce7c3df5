"""The course environment the hub tests share: the guide builds it in a folder every
account can reach, once per session (the second module's setup only reinstalls somabot).
SOMABOT_HUB_TEST_VENV names an existing one to reuse across sessions."""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def course_env():
    given = os.environ.get("SOMABOT_HUB_TEST_VENV")
    if given:
        yield Path(given)
        return
    folder = Path(tempfile.mkdtemp(prefix="somabot-hub-env-"))
    folder.chmod(0o755)
    try:
        yield folder / "venv"
    finally:
        shutil.rmtree(folder, ignore_errors=True)
