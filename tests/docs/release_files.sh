#!/usr/bin/env bash
# The habits of a released project: a licence, a notice for what carries
# another licence, and a changelog whose newest version is the one the
# binary reports.
#   release_files.sh SOURCE_DIR RECOIL_BINARY
set -euo pipefail
root=$1 recoil=$2
fail() { echo "release_files: $*" >&2; exit 1; }
grep -q "BSD 3-Clause License" "$root/LICENSE" || fail "LICENSE is not the BSD 3-Clause licence"
[ -s "$root/NOTICE" ] || fail "NOTICE is missing or empty"
newest=$(grep -m1 -o -E '^## \[[0-9]+\.[0-9]+\.[0-9]+\]' "$root/CHANGELOG.md" | tr -d '#[] ') ||
  fail "CHANGELOG.md has no '## [X.Y.Z]' heading"
reported=$("$recoil" --version | awk '{print $2}')
[ "$newest" = "$reported" ] || fail "CHANGELOG.md's newest version is $newest, recoil --version says $reported"
# Every licence file shipped beside a fixture is named in NOTICE.
while IFS= read -r f; do
  rel=${f#"$root"/}
  grep -q "$(dirname "$rel")" "$root/NOTICE" || fail "$rel is not named in NOTICE"
done < <(find "$root/tests/fixtures" "$root/scenarios" "$root/core" -iname 'LICENSE*' -type f)
echo "release files: LICENSE, NOTICE, CHANGELOG.md $newest = recoil --version"
