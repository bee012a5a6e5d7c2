#!/usr/bin/env bash
# The Cortex-M4F example end to end: builds firmware_core/m4-example with the built-in table and
# a record's sensor counts embedded, reports its flash and RAM (arm-none-eabi-size), runs it on
# QEMU's mps2-an386 with semihosting, and checks that its frame stream (alarm timeline) is
# byte-identical to the host's `generator device replay`. Prints the executed instructions per sample
# on the emulated M4 for 1, 4 and 16 bridges (ground mode), and the host's (callgrind) if
# valgrind is installed.
#   bash .ci/e2e-m4.sh
# Uses the baked tables/derailment_fragility.drft when it exists, otherwise a TEST table with
# invented values (firmware_ffi example `test_table`), said so in the output.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

if ! command -v qemu-system-arm >/dev/null 2>&1 || ! command -v arm-none-eabi-size >/dev/null 2>&1; then
  apt-get update -qq
  apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends qemu-system-arm binutils-arm-none-eabi >/dev/null
fi
if ! command -v valgrind >/dev/null 2>&1; then
  apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends valgrind >/dev/null ||
    echo "NOTICE: valgrind not installable; the host instruction count is skipped"
fi
rustup target add thumbv7em-none-eabihf >/dev/null 2>&1 || true

out=target/e2e
mkdir -p "$out"
# the generator built by `cargo test --workspace` (test profile); see e2e-ffi.sh
gen=${GENERATOR:-target/debug/generator}
[ -x "$gen" ] || cargo build --quiet --locked -p generator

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
  echo "NOTICE: ../shared not found; using the built-in synthetic motion $record"
fi

echo "--- host: $record, ground mode, bridge 2.9 Hz, 100 Hz"
"$gen" device replay "$record" --pga 4 --bridge-freq 2.9 --mode ground --table "$table" \
  --counts "$out/m4_counts.txt" --frames "$out/m4_host.bin"

echo "--- Cortex-M4F example: size of the application alone (no instruction-count code)"
elf=firmware_core/m4-example/target/thumbv7em-none-eabihf/release/m4-example
(cd firmware_core/m4-example &&
  M4_TABLE="$root/$table" M4_SIGNAL="$root/$out/m4_counts.txt" cargo build --quiet --release --locked --no-default-features)
arm-none-eabi-size "$elf"
sig_bytes=$(( $(wc -l <"$out/m4_counts.txt") * 4 ))
echo "(text includes the embedded signal, $sig_bytes bytes, and the table, $(wc -c <"$table") bytes; the stack is not in these figures: the binary prints its measured stack use)"
echo "--- Cortex-M4F example with the instruction counts: size"
(cd firmware_core/m4-example &&
  M4_TABLE="$root/$table" M4_SIGNAL="$root/$out/m4_counts.txt" cargo build --quiet --release --locked)
arm-none-eabi-size "$elf"

echo "--- Cortex-M4F example: run on QEMU mps2-an386"
set +e
(cd firmware_core/m4-example &&
  M4_TABLE="$root/$table" M4_SIGNAL="$root/$out/m4_counts.txt" timeout 120 cargo run --quiet --release --locked </dev/null) >"$out/m4.log" 2>&1
rc=$?
set -e
grep -v '^frame ' "$out/m4.log" || true
if [ "$rc" -ne 0 ]; then
  echo "QEMU run failed with status $rc (1 panic/HardFault, 124 hang, 134 lockup)" >&2
  exit 1
fi

m4_hex=$(grep '^frame ' "$out/m4.log" | awk '{printf "%s", $2}')
host_hex=$(od -An -tx1 -v "$out/m4_host.bin" | tr -d ' \n')
if [ "$m4_hex" != "$host_hex" ]; then
  echo "M4 frames differ from the host's" >&2
  echo "m4:   $m4_hex" >&2
  echo "host: $host_hex" >&2
  exit 1
fi
echo "M4 frame stream identical to the host's ($(( ${#host_hex} / 2 )) bytes, $(grep -c '^frame ' "$out/m4.log") frames)"

if command -v valgrind >/dev/null 2>&1; then
  echo "--- host instructions per sample (same counts and configuration)"
  bash firmware_core/ffi/bench/callgrind_ground.sh "$table" "$out/m4_counts.txt"
fi
echo "e2e-m4: ok"
