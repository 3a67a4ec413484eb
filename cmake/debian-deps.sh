#!/usr/bin/env bash
# Installs the Debian 12 packages that hrad's build, tests and examples need, and only those that
# are missing. Run by `make demo` and `make test`; `--test` adds the sanitizer build's compiler
# (make test), `--bench` what the benchmarks need (make bench), `--fuzz` the compiler of the
# libFuzzer target (make fuzz). Not root and something missing: says what to install and exits
# non-zero. Nothing is downloaded but Debian's own packages.
set -euo pipefail

packages=(
  # toolchain
  cmake g++ make ninja-build
  # hrad::core
  libglm-dev
  # hrad::openmesh
  libopenmesh-dev
  # hrad::embree
  libembree-dev libtbb-dev
  # hrad::io
  libtinygltf-dev nlohmann-json3-dev libstb-dev libopenexr-dev
  # the hrad command line
  libcli11-dev
  # tests
  catch2
)
if [ "${1:-}" = "--bench" ]; then
  # bench_kernels (Google Benchmark), the plots of plot_tradeoff.py, and the virtual environment
  # benchmarks/mitsuba_reference.py installs Mitsuba 3 into
  packages+=(libbenchmark-dev python3-matplotlib python3-venv)
fi
if [ "${1:-}" = "--test" ]; then
  # clang++-14 and its sanitizer runtimes, for the unit tests under ASan and UBSan (the asan preset)
  packages+=(clang-14 libclang-rt-14-dev)
fi
if [ "${1:-}" = "--fuzz" ]; then
  # clang++-14 with libFuzzer and the sanitizer runtimes (libclang_rt.fuzzer-x86_64.a is in
  # libclang-rt-14-dev), for tests/fuzz
  packages+=(clang-14 libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [ "$status" = "installed" ] || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "debian-deps: all ${#packages[@]} packages are installed"
  exit 0
fi

echo "debian-deps: missing: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "debian-deps: not root, so cannot install them; run as root, or:" >&2
  echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "debian-deps: installed ${missing[*]}"
