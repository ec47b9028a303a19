#!/usr/bin/env bash
# The layers of core/src keep their direction (docs/architecture.md):
#   core/src/output/  includes nothing of the pipeline (recoil/pipeline/, or a
#                     header whose sources are in core/src/pipeline/);
#   core/src/config/  includes nothing of the simulation (a header whose
#                     sources are in core/src/simulation/) nor of the pipeline.
# Every include is followed through the headers it names, so a back-edge
# through a shared header counts too. Exits 1 naming each file, the header and
# the chain of includes that reaches it.
#   include_layers.sh ROOT             check the tree at ROOT
#   include_layers.sh --self-test ROOT check that a back-edge put into a copy of ROOT's core/ is found
set -euo pipefail

if [ "${1:-}" = "--self-test" ]; then
  root=$2
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' EXIT
  cp -r "$root/core" "$scratch/core"
  "$0" "$scratch" >/dev/null || { echo "self-test: the copy of $root fails before a back-edge is put in"; exit 1; }
  # A back-edge through a header that output/ already includes, and one straight from config/.
  sed -i '0,/#include "recoil\/core\/output_file.hpp"/s//#include "recoil\/core\/output_file.hpp"\n#include "recoil\/pipeline\/rollout.hpp"/' \
    "$scratch/core/include/recoil/core/replay.hpp"
  printf '#include "recoil/core/vec_env.hpp"\n' >>"$scratch/core/src/config/table_reader.cpp"
  if out=$("$0" "$scratch"); then
    echo "self-test: back-edges put into the copy were not found"
    exit 1
  fi
  for want in "core/src/output/replay.cpp includes recoil/pipeline/rollout.hpp" \
              "core/src/config/table_reader.cpp includes recoil/core/vec_env.hpp"; do
    grep -qF "$want" <<<"$out" || { echo "self-test: no line '$want' in:"; echo "$out"; exit 1; }
  done
  echo "self-test: both back-edges found"
  exit 0
fi

root=$1
include_dirs=("$root/core/include" "$root/core/learning/include" "$root/core/deploy/include")

# The file an include line names: beside the including file, else in an include folder.
locate() {
  local from_dir=$1 name=$2 dir
  [ -f "$from_dir/$name" ] && { echo "$from_dir/$name"; return; }
  for dir in "${include_dirs[@]}"; do
    [ -f "$dir/$name" ] && { echo "$dir/$name"; return; }
  done
  return 0  # a system or generated header: not followed
}

# Is `name` (as included, "recoil/core/x.hpp") a header of the layer whose sources are in core/src/<layer>/?
belongs_to() {
  local name=$1 layer=$2
  [ "$layer" = pipeline ] && [[ $name == recoil/pipeline/* ]] && return 0
  [[ $name == recoil/core/* ]] || return 1
  local stem
  stem=$(basename "$name" .hpp)
  [ -f "$root/core/src/$layer/$stem.cpp" ]
}

failures=0
# check FILE LAYER...: walks FILE's includes depth first.
check() {
  local file=$1
  shift
  local -a forbidden=("$@")
  local -A seen=()
  local -a stack=("$file|${file#"$root"/}")
  while ((${#stack[@]})); do
    local top=${stack[-1]}
    unset 'stack[-1]'
    local current=${top%%|*} chain=${top#*|}
    local name
    while IFS= read -r name; do
      local layer
      for layer in "${forbidden[@]}"; do
        if belongs_to "$name" "$layer"; then
          echo "${file#"$root"/} includes $name, a header of core/src/$layer/ (through $chain)"
          failures=$((failures + 1))
        fi
      done
      [ -n "${seen[$name]:-}" ] && continue
      seen[$name]=1
      local found
      found=$(locate "$(dirname "$current")" "$name")
      [ -n "$found" ] && stack+=("$found|$chain -> $name")
    done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$current")
  done
}

for f in "$root"/core/src/output/*.cpp "$root"/core/src/output/*.hpp; do
  [ -f "$f" ] && check "$f" pipeline
done
for f in "$root"/core/src/config/*.cpp "$root"/core/src/config/*.hpp; do
  [ -f "$f" ] && check "$f" simulation pipeline
done
((failures == 0)) || exit 1
echo "core/src/output includes nothing of the pipeline; core/src/config nothing of the simulation or the pipeline"
