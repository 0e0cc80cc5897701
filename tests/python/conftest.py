import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("IMRL_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
EXAMPLES = SOURCE_DIR / "examples" / "python"
SIGNALS = pathlib.Path(__file__).resolve().parent / "signals"


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Runs the test in its own empty folder."""
    monkeypatch.chdir(tmp_path)
    return tmp_path
