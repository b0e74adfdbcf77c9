#!/usr/bin/env bash
# Installs the Debian package $1 when the shared library $2 (a soname, as
# ldconfig lists it) is missing. Needs root (as CI and the sandbox run).
set -euo pipefail
package="$1"
library="$2"
if ! ldconfig -p | grep -q "$library"; then
    echo "$library not found; installing Debian's $package" >&2
    apt-get update -qq && apt-get install -y -qq "$package" >/dev/null
fi
