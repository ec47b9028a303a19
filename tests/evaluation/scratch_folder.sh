# Sourced first by the evaluation's shell tests:
# strict mode, and a scratch folder $out that is removed however the test ends.
set -euo pipefail
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
