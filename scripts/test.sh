#!/usr/bin/env bash
# The test command: fetches what the tests need (the native MuJoCo library, Debian's Chromium for
# the console's browser test; pyarrow and openpi-client are installed into .deps/ by the tests
# that use them) and runs the whole workspace's tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/install_chromium.sh
cargo test --workspace "$@"
