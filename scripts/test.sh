#!/usr/bin/env bash
# Every check and test of the workspace, in one release profile so that each crate builds once.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never

if ! command -v python3 >/dev/null; then
    echo "python3 not found: the Python module's tests need Python 3.9 or newer" >&2
    exit 1
fi
if ! command -v cargo >/dev/null; then
    echo "cargo not found: install Rust (https://rustup.rs) first" >&2
    exit 1
fi
rustup component add rustfmt clippy >/dev/null 2>&1 || true

# The render tests draw on whatever adapter there is; a machine without a GPU needs Mesa's
# software Vulkan (lavapipe). They fail, never skip, without one.
if ! ls /usr/share/vulkan/icd.d/lvp_icd.*.json >/dev/null 2>&1 && command -v apt-get >/dev/null; then
    echo "== installing Mesa's Vulkan driver (lavapipe)"
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq mesa-vulkan-drivers libvulkan1 >/dev/null
fi

# The viewer's tests open real windows on a private X server and drive them with xdotool.
if { ! command -v Xvfb >/dev/null || ! command -v xdotool >/dev/null; } && command -v apt-get >/dev/null; then
    echo "== installing Xvfb and xdotool (the viewer's tests)"
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq xvfb xdotool >/dev/null
fi

# The study's plots draw their text with DejaVu Sans (any TrueType font via SPHFLUID_FONT).
if [ -z "${SPHFLUID_FONT:-}" ] && ! ls /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf >/dev/null 2>&1 \
    && command -v apt-get >/dev/null; then
    echo "== installing the DejaVu fonts (the study's plots)"
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq fonts-dejavu-core >/dev/null
fi

# Mesa's GL driver complains on every adapter probe when no runtime directory is set.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
    XDG_RUNTIME_DIR="$(mktemp -d)"
    export XDG_RUNTIME_DIR
fi

echo "== fmt"
cargo fmt --all -- --check
echo "== clippy"
cargo clippy --release --workspace --all-targets -- -D warnings
echo "== rustdoc"
RUSTDOCFLAGS="-D warnings" cargo doc --release --workspace --no-deps
echo "== tests"
cargo test --release --workspace
echo "== benches compile"
cargo bench --workspace --no-run

echo "== python module"
python3 -m pip install -q --disable-pip-version-check numpy pytest mypy "dask[distributed]"
python3 -m pip install -q --disable-pip-version-check --force-reinstall ./crates/sph-py
python3 -m pytest -q crates/sph-py/tests
echo "== python stubs"
(cd /tmp && python3 -m mypy.stubtest sphfluid)
python3 -m mypy --strict crates/sph-py/python/sphfluid
