#!/usr/bin/env bash
# Bad flight logs get one clear line naming the file, exit code 1, and no
# fragment left behind: a truncated log, a corrupt byte stream, a corrupt
# msg_size or format that would ask for a huge allocation, a file that is not
# a ULog, a folder, a missing file, and a log without the topics identify needs.
#   ulog_bad_input.sh RECOIL SOURCE_DIR WORK_DIR
set -euo pipefail
recoil=$1 src=$2 work=$3/ulog_bad_input
rm -rf "$work" && mkdir -p "$work"
small=$src/tests/fixtures/px4_logs/sample_log_small.ulg
expect_error() {  # FILE PATTERN: identify FILE --out must fail with one line naming FILE and matching PATTERN
  local file=$1 pattern=$2 code=0
  "$recoil" identify "$file" --mass 1 --out "$work/fragment.toml" >"$work/out.txt" 2>"$work/err.txt" || code=$?
  [ "$code" = 1 ] || { echo "FAIL: $file: exit code $code"; cat "$work/err.txt"; exit 1; }
  [ "$(wc -l <"$work/err.txt")" = 1 ] || { echo "FAIL: $file: not one line:"; cat "$work/err.txt"; exit 1; }
  grep -qF "$file" "$work/err.txt" || { echo "FAIL: the error does not name $file: $(cat "$work/err.txt")"; exit 1; }
  grep -Eq "$pattern" "$work/err.txt" || { echo "FAIL: $file: '$(cat "$work/err.txt")' is not /$pattern/"; exit 1; }
  [ -z "$(ls "$work" | grep fragment)" ] || { echo "FAIL: $file: a fragment was left behind"; exit 1; }
  echo "ok: $(cat "$work/err.txt")"
}
head -c 500000 "$small" >"$work/truncated.ulg"
expect_error "$work/truncated.ulg" "truncated"
head -c 10 "$small" >"$work/header_only.ulg"
expect_error "$work/header_only.ulg" "shorter than the 16-byte header"
# The type byte of a data message half-way through the file turned into an unknown type.
python3 - "$small" "$work/corrupt.ulg" <<'PY'
import struct, sys
data = bytearray(open(sys.argv[1], 'rb').read())
pos = 16
while True:  # walk the messages: uint16 size, uint8 type, payload
    size, kind = struct.unpack_from('<HB', data, pos)
    if kind == ord('D') and pos > len(data) // 2:
        data[pos + 2] = 0x7F
        break
    pos += 3 + size
open(sys.argv[2], 'wb').write(data)
PY
expect_error "$work/corrupt.ulg" "corrupt: an unknown message type"
# A format with an array of 60 000 doubles and a msg_size of 65535 at the end of the file.
python3 - "$work/huge.ulg" <<'PY'
import struct, sys
out = b'ULog\x01\x12\x35\x01' + struct.pack('<Q', 0)
fmt = b'big:uint64_t timestamp;double[60000] v;'
out += struct.pack('<HB', len(fmt), ord('F')) + fmt
out += struct.pack('<HB', 0xFFFF, ord('D')) + b'\x00' * 100
open(sys.argv[1], 'wb').write(out)
PY
expect_error "$work/huge.ulg" "larger than a message can carry"
printf 'not a log at all, just text\n' >"$work/text.ulg"
expect_error "$work/text.ulg" "not a ULog file"
mkdir -p "$work/folder.ulg"
expect_error "$work/folder.ulg" "not a regular file"
expect_error "$work/missing.ulg" "cannot open"
# A log that holds none of the topics identify needs (only a cpuload topic).
python3 - "$work/no_topics.ulg" <<'PY'
import struct, sys
out = b'ULog\x01\x12\x35\x01' + struct.pack('<Q', 0)
fmt = b'cpuload:uint64_t timestamp;float load;'
out += struct.pack('<HB', len(fmt), ord('F')) + fmt
out += struct.pack('<HB', 3 + 7, ord('A')) + struct.pack('<BH', 0, 0) + b'cpuload'
for k in range(50):
    out += struct.pack('<HB', 2 + 12, ord('D')) + struct.pack('<HQf', 0, 1000 * k, 0.5)
open(sys.argv[1], 'wb').write(out)
PY
expect_error "$work/no_topics.ulg" "none of hover thrust, IMU noise and rate response"
