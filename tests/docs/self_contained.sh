#!/usr/bin/env bash
# The repository stands alone: no file refers to a file outside it, and every
# relative link of the Markdown docs points at a file that is there.
set -euo pipefail
root=$1
cd "$root"
files=$(find . \( -path ./.git -o -path './build*' -o -name node_modules \) -prune -o -type f -print |
        grep -v -E '\.(pt|png|so|a|o)$' | grep -v '^./tests/docs/self_contained.sh$')
status=0
for pattern in '\.\./shared' 'SPEC\.md' 'SPEC §'; do
  if hits=$(grep -n -E "$pattern" $files 2>/dev/null); then
    echo "refers outside the repository ($pattern):"; echo "$hits"; status=1
  fi
done
for md in $(echo "$files" | grep '\.md$'); do
  dir=$(dirname "$md")
  # [text](target) with a relative target, without its #anchor
  { grep -o -E '\]\([^)#: ]+(#[^)]*)?\)' "$md" || true; } | sed -E 's/^\]\(//; s/\)$//; s/#.*//' | while read -r target; do
    [ -z "$target" ] && continue
    [ -e "$dir/$target" ] || { echo "$md: link to $target: no such file"; exit 1; }
  done || status=1
done
exit $status
