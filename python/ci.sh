#!/usr/bin/env bash
# The Python package's CI (run at the end of .ci/run): a virtual environment with maturin, numpy
# and pytest from PyPI, the package built and installed into it (`maturin develop --release`,
# into python/target), then its tests. The tests compare with the command line built by the
# library's test step (target/release/stickyfeet): with STICKYFEET_REQUIRE_CLI=1 a missing
# binary fails them rather than skipping them.
# The build (the library again, with pyo3 and numpy, in the library's release profile) is most
# of the time.
set -euo pipefail
cd "$(dirname "$0")"

venv="${STICKYFEET_VENV:-$(cd .. && pwd)/.venv}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "maturin>=1.9.4,<2" numpy pytest
export VIRTUAL_ENV="$venv"
export PATH="$venv/bin:$PATH"

cargo fmt --check
time maturin develop --release --locked
STICKYFEET_REQUIRE_CLI=1 python -m pytest tests -q
