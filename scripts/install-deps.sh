#!/usr/bin/env bash
# Installs the Debian 12 packages cald needs. Idempotent; silent when everything is there.
#   scripts/install-deps.sh            build + tests
#   scripts/install-deps.sh --fuzz     also clang and its sanitizer runtimes (libFuzzer targets)
set -euo pipefail

packages=(
    build-essential cmake ninja-build pkg-config
    libeigen3-dev        # dense and sparse linear algebra
    libsuitesparse-dev   # CHOLMOD sparse Cholesky
    libopenblas0-openmp  # an optimised BLAS for CHOLMOD's supernodal factorisation (libblas.so.3);
                         # the OpenMP build: the pthread one's idle workers spin beside the map
    zlib1g-dev           # .gz input
    libgiftiio-dev       # GIfTI surfaces
    libpng-dev           # 16-bit PNG geometry images
    libnifti2-dev        # NIfTI-1/NIfTI-2 label maps (.nii, .nii.gz)
    libcgal-dev          # mesh repair and decimation (CGAL Polygon Mesh Processing), outside the core
    libcli11-dev nlohmann-json3-dev libfmt-dev   # the command line and its reports
    libgtest-dev libgmock-dev libbenchmark-dev   # tests and benchmarks
)
if [[ "${1:-}" == "--fuzz" ]]; then
    packages+=(clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

sudo=""
if [[ "$(id -u)" -ne 0 ]]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}" >&2
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" \
    >/dev/null
