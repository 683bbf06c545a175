#!/usr/bin/env bash
# Fetches the native MuJoCo 3.17.0 library from the pinned PyPI wheel into .deps/mujoco/lib
# (git-ignored) and links it under the names the build (libmujoco.so) and the loader
# (libmujoco.so.3.17.0, its SONAME) look for, then the baselines' text encoder
# (scripts/fetch_text_encoder.sh). Idempotent: does nothing when both are already in place.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
version=3.17.0
lib="$root/.deps/mujoco/lib"
if [ -f "$lib/libmujoco.so.$version" ] && [ -L "$lib/libmujoco.so" ]; then
  exec bash "$root/scripts/fetch_text_encoder.sh"
fi
python=${PYTHON:-python3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "setup: fetching mujoco==$version wheel from PyPI" >&2
"$python" -m pip download --quiet --no-cache-dir --no-deps --only-binary :all: "mujoco==$version" -d "$tmp"
wheel=$(ls "$tmp"/mujoco-"$version"-*.whl | head -n 1)
mkdir -p "$lib"
"$python" - "$wheel" "$lib" "$version" <<'PY'
import os, sys, zipfile, tempfile
wheel, lib, version = sys.argv[1:]
name = f"mujoco/libmujoco.so.{version}"
with zipfile.ZipFile(wheel) as z:
    data = z.read(name)
fd, tmp = tempfile.mkstemp(dir=lib)
with os.fdopen(fd, "wb") as f:
    f.write(data)
os.chmod(tmp, 0o755)
os.replace(tmp, os.path.join(lib, f"libmujoco.so.{version}"))
PY
ln -sfn "libmujoco.so.$version" "$lib/libmujoco.so"
echo "setup: MuJoCo $version in $lib" >&2
bash "$root/scripts/fetch_text_encoder.sh"
