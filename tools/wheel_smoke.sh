#!/usr/bin/env bash
# The wheel of dist/ (`make wheel`) installed the way a user without a compiler or GSL
# would: checks the wheel carries the license texts and GSL, downloads its runtime
# dependencies (NumPy, cffi, tqdm, Matplotlib and theirs) into a wheelhouse (the only step
# that needs the network, and pip's cache makes it quick), installs it into a fresh venv
# with `pip install --no-index --find-links <wheelhouse>`, then runs tools/wheel_smoke.py
# there with PATH holding only the venv's bin (no cc, gcc, cmake, gsl-config).
# Usage: tools/wheel_smoke.sh [PYTHON]   (default python3; `make wheel-test` passes .venv's)
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
py=${1:-python3}

shopt -s nullglob
wheels=(dist/zener-*-manylinux*.whl)
if [ "${#wheels[@]}" -ne 1 ]; then
  echo "wheel_smoke: expected one manylinux wheel in dist/ (make wheel), found ${#wheels[@]}" >&2
  exit 1
fi
wheel=$repo/${wheels[0]}
echo "wheel_smoke: $wheel ($(du -k "$wheel" | cut -f1) KiB)"

# the license texts in .dist-info/licenses/, GSL and its CBLAS in zener.libs/
"$py" - "$wheel" <<'PY'
import sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
for want in ("LICENSE", "GSL-NOTICE.txt"):
    hits = [n for n in names if n.endswith(".dist-info/licenses/" + want)]
    assert hits, f"the wheel has no .dist-info/licenses/{want}"
libs = [n for n in names if n.startswith("zener.libs/") and not n.endswith("/")]
for lib in ("libgsl-", "libgslcblas-"):
    assert any(n.startswith("zener.libs/" + lib) for n in libs), f"no {lib}* in zener.libs/: {libs}"
assert not any("_editable" in n for n in names), "the wheel carries an editable hook"
print("wheel_smoke: licenses and", ", ".join(libs), "in the wheel")
PY

wheelhouse=$repo/build/wheelhouse
"$py" -m pip download -q -d "$wheelhouse" "$wheel"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$py" -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install -q --no-index --find-links "$wheelhouse" "$wheel"

cd "$tmp"
env -i PATH="$tmp/venv/bin" HOME="$tmp" MPLBACKEND=Agg \
  "$tmp/venv/bin/python" "$repo/tools/wheel_smoke.py" "$tmp/fig18.png"
