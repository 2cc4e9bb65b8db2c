#!/usr/bin/env bash
# The Python package's CI (run at the end of .ci/run): a virtual environment with maturin, numpy
# and pytest from PyPI, the package built and installed into it (`maturin develop --release`,
# into python/target), then its tests. The tests compare with the command line built by the
# library's test step (target/release/stickyfeet): with STICKYFEET_REQUIRE_CLI=1 a missing
# binary fails them rather than skipping them.
#
# The build is most of the time. By default it uses the release profile without LTO and with
# the default codegen units (CARGO_PROFILE_RELEASE_* below): the same bits (tests/golden.rs's
# hash is one of the tests), built in less time. PYTHON_CI_FULL_PROFILE=1 keeps the package's
# own profile (the library's: thin LTO, one codegen unit), as `pip install ./python` builds it.
set -euo pipefail
cd "$(dirname "$0")"

venv="${STICKYFEET_VENV:-$PWD/../.venv}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "maturin>=1.9.4,<2" numpy pytest
export VIRTUAL_ENV="$venv"
export PATH="$venv/bin:$PATH"

if [ "${PYTHON_CI_FULL_PROFILE:-0}" != 1 ]; then
    export CARGO_PROFILE_RELEASE_LTO=false
    export CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16
fi
cargo fmt --check
time maturin develop --release --locked
STICKYFEET_REQUIRE_CLI=1 python -m pytest tests -q
