#!/usr/bin/env bash
# Runs the C ABI fuzzers (bounded slices; FlexibleBeam and the Reference-FMUs'
# BouncingBall, a model with events), the lifecycle / FMU-state cycles and
# the FMU-state, second-model, controller, FMI 3.0, events and types tests under valgrind memcheck: any invalid
# access, use of uninitialised memory or definitely/indirectly lost block fails
# the run.
#   FUZZ_SEEDS, FUZZ_ITERATIONS, CYCLES: size of the slice (defaults below).
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v valgrind >/dev/null; then
    echo "valgrind not found; installing it (Debian package valgrind)" >&2
    apt-get update -qq && apt-get install -y -qq valgrind >/dev/null
fi
# Optimised test binaries keep the valgrind run short; the checks are the same.
executables=$(cargo test --release -p fmu-tests --test fuzz --test cycles --test fmu_state --test generic_model --test controller --test fmi3 --test events --test types --no-run --message-format=json 2>/dev/null \
    | python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] in ("fuzz", "cycles", "fmu_state", "generic_model", "controller", "fmi3", "events", "types"):
        print(m["executable"])')
[ -n "$executables" ] || { echo "valgrind.sh: no test executables built" >&2; exit 1; }
# Memcheck reports a block lost or misused in any one cycle, so the cycles
# need not be many: 1000 lifecycles (100 state round trips, 100 instances
# left holding states) run every path of a cycle many times over, in about
# two minutes (natively the tests run 10,000).
export FUZZ_SEEDS="${FUZZ_SEEDS:-20}" FUZZ_ITERATIONS="${FUZZ_ITERATIONS:-4000}" CYCLES="${CYCLES:-1000}"
# The FMI 3.0 fuzzer's slice.
export FMI3_FUZZ_SEEDS="${FMI3_FUZZ_SEEDS:-10}" FMI3_FUZZ_CALLS="${FMI3_FUZZ_CALLS:-1500}"
for exe in $executables; do
    echo "valgrind: $(basename "$exe") (FUZZ_SEEDS=$FUZZ_SEEDS FUZZ_ITERATIONS=$FUZZ_ITERATIONS CYCLES=$CYCLES)"
    valgrind --quiet --error-exitcode=99 --leak-check=full \
        --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect \
        "$exe" --test-threads=1
done
