#!/usr/bin/env bash
# End to end through the C ABI: regenerates the C header (fails if the committed one is stale),
# builds the static library, compiles the C example with gcc against it, runs a record through
# it and checks that its frame stream is byte-identical to `generator device replay`'s.
#   bash .ci/e2e-ffi.sh
# Uses the baked tables/derailment_fragility.drft when it exists, otherwise a TEST table with
# invented values (firmware_ffi example `test_table`), said so in the output.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v cbindgen >/dev/null 2>&1 || ! command -v gcc >/dev/null 2>&1; then
  apt-get update -qq
  apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends cbindgen gcc libc6-dev >/dev/null
fi

out=target/e2e
mkdir -p "$out"

echo "--- C header up to date (cbindgen $(cbindgen --version | awk '{print $2}'))"
(cd firmware_core/ffi && cbindgen --quiet --config cbindgen.toml --crate firmware_ffi --output "../../$out/firmware_ffi.h")
diff -u firmware_core/ffi/include/firmware_ffi.h "$out/firmware_ffi.h"

echo "--- static library and C example"
cargo build --quiet --locked -p firmware_ffi --release
gcc -std=c11 -Wall -Wextra -Werror -O2 -I firmware_core/ffi/include \
  firmware_core/ffi/examples/replay.c target/release/libfirmware_ffi.a -lpthread -ldl -lm -o "$out/replay_c"

table=tables/derailment_fragility.drft
if [ ! -f "$table" ]; then
  table="$out/test_table.drft"
  cargo run --quiet --locked -p firmware_ffi --example test_table -- "$table"
  echo "NOTICE: no baked table yet; using a TEST table with invented values ($table)"
fi

if [ -d ../shared/records/fema-p695-far-field ]; then
  record=../shared/records/fema-p695-far-field/RSN1111_KOBE_NIS000.AT2
else
  record=suite:5
  echo "NOTICE: ../shared not found; replaying the built-in synthetic motion $record"
fi

# the generator built by `cargo test --workspace` (test profile): replay's frames do not depend
# on the optimisation level, and a second, release build of the generator would cost minutes
gen=${GENERATOR:-target/debug/generator}
[ -x "$gen" ] || cargo build --quiet --locked -p generator
for mode in deck ground; do
  echo "--- $record, $mode mode, bridge 2.9 Hz, 100 Hz: generator device replay vs C example"
  "$gen" device replay "$record" --pga 4 --bridge-freq 2.9 --mode "$mode" --table "$table" \
    --frames "$out/host_$mode.bin" --counts "$out/counts_$mode.txt"
  "$out/replay_c" "$table" "$out/counts_$mode.txt" "$out/c_$mode.bin" "$mode" 2.9
  cmp "$out/host_$mode.bin" "$out/c_$mode.bin"
  "$gen" device decode "$out/c_$mode.bin" --rate 100 >"$out/c_$mode.jsonl"
  echo "frame streams identical ($(wc -c <"$out/c_$mode.bin") bytes, $(wc -l <"$out/c_$mode.jsonl") messages)"
done
echo "e2e-ffi: ok"
