#!/usr/bin/env bash
# A shipped file does not carry where it was made: no file under scenarios/
# (scenarios, curves, policy files and their training logs, tuning logs)
# holds an absolute path of a machine. Policy files are searched byte by byte:
# libtorch stores their fields (data.pkl, where trained_on lives) uncompressed.
set -euo pipefail
root=$1
cd "$root"
pattern='/(work|home|tmp|root|Users|mnt|scratch)/|[A-Z]:\\Users\\'
if hits=$(grep -a -r -l -E "$pattern" scenarios/); then
  echo "files under scenarios/ holding an absolute path:"
  for f in $hits; do
    echo "  $f: $(grep -a -o -E "[^ ('\"]*($pattern)[^ )'\"]*" "$f" | head -3 | tr '\n' ' ')"
  done
  exit 1
fi
# The check itself sees a path inside a policy file's fields.
probe=$(mktemp)
trap 'rm -f "$probe"' EXIT
printf 'PK\3\4 trained_on scenario (/home/someone/train.toml)' > "$probe"
grep -a -q -E "$pattern" "$probe"
echo "no absolute path under scenarios/ ($(find scenarios -type f | wc -l) files)"
