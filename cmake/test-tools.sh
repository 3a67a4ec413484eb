#!/usr/bin/env bash
# Installs the tools hrad's tests run but the library never needs: the Khronos glTF Validator (npm
# package gltf-validator, pinned in tests/tools/package-lock.json), into DIR (default build/tools).
# Run by `make test`. Node.js and npm come from the machine, or from Debian's packages when
# missing; the validator comes from the npm registry, once (it is not reinstalled while the lock
# file is unchanged).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build/tools}

if ! command -v npm >/dev/null 2>&1 || ! command -v node >/dev/null 2>&1; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "test-tools: Node.js and npm are missing; install them (apt-get install nodejs npm)" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends nodejs npm
fi

if [ -f "$dir/node_modules/gltf-validator/package.json" ] &&
   cmp -s tests/tools/package-lock.json "$dir/package-lock.json"; then
  echo "test-tools: gltf-validator is installed in $dir"
  exit 0
fi
mkdir -p "$dir"
cp tests/tools/package.json tests/tools/package-lock.json "$dir/"
(cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
echo "test-tools: installed gltf-validator in $dir"
