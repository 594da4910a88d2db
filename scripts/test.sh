#!/usr/bin/env bash
# Builds cald and runs its tests.
#   scripts/test.sh               Release build, every test (skips those needing ../shared/data
#                                 when it is absent)
#   scripts/test.sh --sanitize    the same under AddressSanitizer + UndefinedBehaviorSanitizer
#   scripts/test.sh --fuzz N      builds the libFuzzer targets and runs each for N seconds
#   scripts/test.sh --all         all three (what CI runs), fuzzing 20 s per target
set -euo pipefail
cd "$(dirname "$0")/.."

release=1 sanitize=0 fuzz_seconds=0
case "${1:-}" in
    "") ;;
    --sanitize) release=0 sanitize=1 ;;
    --fuzz) release=0 fuzz_seconds="${2:?--fuzz needs a number of seconds}" ;;
    --all) sanitize=1 fuzz_seconds=20 ;;
    *) echo "usage: scripts/test.sh [--sanitize | --fuzz SECONDS | --all]" >&2; exit 1 ;;
esac

if [[ "$fuzz_seconds" -gt 0 ]]; then scripts/install-deps.sh --fuzz; else scripts/install-deps.sh; fi
jobs="$(nproc)"

run_preset() {
    local preset="$1"
    echo "== $preset: configure and build"
    cmake --preset "$preset" >/dev/null
    cmake --build --preset "$preset" -j "$jobs"
    echo "== $preset: test"
    ctest --preset "$preset" -j "$jobs"
}

[[ "$release" -eq 1 ]] && run_preset release
[[ "$sanitize" -eq 1 ]] && run_preset asan

if [[ "$fuzz_seconds" -gt 0 ]]; then
    echo "== fuzz: configure and build"
    cmake --preset fuzz >/dev/null
    cmake --build --preset fuzz -j "$jobs"
    work="$(mktemp -d)"
    trap 'rm -rf "$work"' EXIT
    for target in build/fuzz/tests/fuzz/fuzz_*; do
        name="$(basename "$target")"
        seeds="tests/fuzz/corpus/${name#fuzz_}"
        mkdir -p "$work/$name"
        [[ -d "$seeds" ]] && cp "$seeds"/* "$work/$name/" 2>/dev/null || true
        dict=()
        [[ -f "tests/fuzz/${name#fuzz_}.dict" ]] && dict=(-dict="tests/fuzz/${name#fuzz_}.dict")
        echo "== fuzz: $name for ${fuzz_seconds}s"
        "$target" "${dict[@]}" -max_total_time="$fuzz_seconds" -max_len=65536 -rss_limit_mb=2048 \
            -timeout=10 -print_final_stats=0 -artifact_prefix="$work/$name-" "$work/$name" \
            >"$work/$name.log" 2>&1 || {
            echo "fuzz: $name found a failure:" >&2
            tail -n 60 "$work/$name.log" >&2
            mkdir -p build/fuzz/artifacts && cp "$work/$name"-* build/fuzz/artifacts/ 2>/dev/null || true
            exit 1
        }
        grep -E "^#[0-9]+.*DONE" "$work/$name.log" | tail -n 1 || true
    done
    echo "fuzz: every target ran ${fuzz_seconds}s without a failure"
fi
