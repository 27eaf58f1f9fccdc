import os
import sys
from pathlib import Path

# The real Godot check keeps its results across builds (~/.cache/swaygen/godot-checks): the tests
# check with the engine itself, and those of that cache name a folder of their own. Set here, so
# that the builds the tests run as processes inherit it too.
os.environ["SWAYGEN_GODOT_CACHE"] = "off"

sys.path.insert(0, str(Path(__file__).resolve().parent))
# the repository root too: tests import the bench scripts (bench.cold_start, bench.physics),
# whether pytest runs as `python -m pytest` (which adds the working folder) or as `pytest`
sys.path.insert(1, str(Path(__file__).resolve().parent.parent))

import pytest  # noqa: E402  (after the path above: the fixtures import test modules)


@pytest.fixture
def project(tmp_path, monkeypatch):
    """A project folder, the working directory, holding spec/grass.sway: the small two-variant
    effect of test_build_step (the build-step and build-reliability tests use it)."""
    from test_build_step import SOURCE

    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec").mkdir()
    (tmp_path / "spec" / "grass.sway").write_text(SOURCE)
    return tmp_path
