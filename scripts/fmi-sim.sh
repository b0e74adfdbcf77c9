#!/usr/bin/env bash
# Builds fmi-sim (rust-fmi's FMI 2.0/3.0 importer, from crates.io) into
# target/fmi-sim when it is not there yet, and prints the binary's path.
# Its build needs libclang (bindgen): Debian's libclang-dev is installed
# when missing. It is built without optimisation (--debug): the tests run
# a few short simulations with it, its numbers are the same, and it builds
# in about 2 minutes on 2 cores (optimised: about 6).
set -euo pipefail
cd "$(dirname "$0")/.."
version=0.7.0
root="${CARGO_TARGET_DIR:-target}/fmi-sim"
binary="$root/bin/fmi-sim"
if [ ! -x "$binary" ] || ! { "$binary" --version 2>&1 || true; } | grep -q "fmi-sim $version"; then
    bash scripts/debian-package.sh libclang-dev 'libclang-14.so (' >&2
    echo "building fmi-sim $version into $root" >&2
    cargo install --quiet --locked --debug --version "$version" --root "$root" fmi-sim >&2
fi
echo "$(cd "$(dirname "$binary")" && pwd)/$(basename "$binary")"
