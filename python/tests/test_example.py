"""The notebook-style example runs (briefly) and says what it promises."""

import pathlib
import subprocess
import sys

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "evolve.py"


def test_the_example_runs(tmp_path):
    done = subprocess.run([sys.executable, str(EXAMPLE), "--steps", "20000", "--rounds", "3",
                           "--out", str(tmp_path / "evolve.png")], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    assert "state hash" in done.stdout
    assert "fastest hunter per round:" in done.stdout
    try:
        import matplotlib  # noqa: F401
        assert (tmp_path / "evolve.png").is_file()
    except ImportError:
        assert "leading_type" in done.stdout
