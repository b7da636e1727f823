#!/usr/bin/env bash
# Fuzzes the scene loader with libFuzzer (cargo fuzz, nightly Rust) for SECONDS (default 300),
# seeded with the scene files; prints libFuzzer's count of executions. Not part of CI.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-300}"
rustup toolchain list | grep -q nightly || rustup toolchain install nightly --profile minimal
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
corpus=fuzz/corpus/scene_loader
mkdir -p "$corpus"
cp scenes/*.toml "$corpus/"
cargo +nightly fuzz run scene_loader "$corpus" -- -max_total_time="$seconds" -rss_limit_mb=2048 2>&1 \
    | tee fuzz/last_run.log | grep -E "^#[0-9]+ +(DONE|pulse|NEW)|Done [0-9]+ runs|SUMMARY|panicked" | tail -5
