"""Shared paths and helpers of the Python package's tests."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"
LONE_ANCESTOR = SCENARIOS / "lone_ancestor.ron"


def cli_binary():
    """The command line built by the library's release tests (CI's test step builds it), or
    None. With STICKYFEET_REQUIRE_CLI=1 (python/ci.sh sets it) a missing binary fails the
    test instead of skipping it."""
    path = pathlib.Path(os.environ.get("STICKYFEET_CLI", REPO / "target" / "release" / "stickyfeet"))
    if path.is_file():
        return path
    if os.environ.get("STICKYFEET_REQUIRE_CLI") == "1":
        pytest.fail(f"no stickyfeet binary at {path}: build it with cargo build --release --locked")
    pytest.skip(f"no stickyfeet binary at {path}")


def run_cli(*args, cwd):
    """Runs the command line; its completed process (stdout and stderr as text)."""
    return subprocess.run([str(cli_binary()), *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, timeout=600)
