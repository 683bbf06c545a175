#!/usr/bin/env bash
# The test command: fetches what the tests need (the native MuJoCo library; pyarrow is installed
# into .deps/pyenv by the test that uses it) and runs the whole workspace's tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo test --workspace "$@"
