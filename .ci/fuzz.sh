#!/usr/bin/env bash
# Fuzzing on nightly: every cargo-fuzz target of firmware_core/fuzz and generator/fuzz for a
# bounded time each (FUZZ_SECONDS, default 45 s: 11 targets, about 8 minutes of fuzzing after
# the build). Prints the executions of each target; fails if any target finds a crash (panic,
# abort, out-of-memory beyond 2 GB, or an input that takes over 10 s).
#
# Corpora live under target/fuzz/corpus (not committed): each starts from the seeds the
# project wrote (firmware_core/fuzz/seeds, generator/fuzz/seeds), the baked table in tables/,
# and, when the record folder `../shared/records` beside the repository exists, the first
# 8 KB of each real record file. Findings are left in <crate>/fuzz/artifacts/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
secs="${FUZZ_SECONDS:-45}"
tdir="$root/target/fuzz"
corpus="$tdir/corpus"
records="${FUZZ_RECORDS:-$root/../shared/records}"

if ! rustup toolchain list | grep -q '^nightly'; then
  rustup toolchain install nightly --profile minimal
fi
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
  cargo install cargo-fuzz --locked
fi
cargo +nightly fuzz --version

# seeds: committed ones, then those made at run time
seed() { # target, committed seed folder
  mkdir -p "$corpus/$1"
  if [ -d "$2/$1" ]; then cp -f "$2/$1"/* "$corpus/$1/"; fi
}
for t in table_decode table_body frame_decode evaluator; do seed "$t" firmware_core/fuzz/seeds; done
for t in at2 text knet jma mseed checkpoint; do seed "$t" generator/fuzz/seeds; done
table=tables/derailment_fragility.drft
cp -f "$table" "$corpus/table_decode/baked.drft"
# the body: bytes 10 .. len-4 (header 10 bytes, CRC 4 bytes)
n=$(wc -c <"$table")
tail -c +11 "$table" | head -c $((n - 14)) >"$corpus/table_body/baked_body"
if [ -d "$records" ]; then
  k=0
  while IFS= read -r -d '' f; do
    k=$((k + 1))
    name="real$k"
    case "$f" in
      *.AT2 | *.at2) head -c 8192 "$f" >"$corpus/at2/$name" ;;
      *.DAT | *.dat) { printf '\003'; head -c 8192 "$f"; } >"$corpus/text/$name" ;;
      *.txt) { printf '\001'; head -c 8192 "$f"; } >"$corpus/text/$name" ;;
      *.csv)
        if head -c 64 "$f" | grep -aq 'SITE CODE='; then
          head -c 8192 "$f" >"$corpus/jma/$name"
        else
          { printf '\000'; head -c 8192 "$f"; } >"$corpus/text/$name"
        fi
        ;;
      *) if head -n 1 "$f" | grep -q '^Origin Time'; then head -c 8192 "$f" >"$corpus/knet/$name"; fi ;;
    esac
  done < <(find "$records" -type f ! -name 'README*' ! -name 'MANIFEST*' -print0 | sort -z)
  echo "seeded from $k real record files"
else
  echo "notice: $records not found; the corpora start from the project's own seeds only"
fi

# build first, so that the time limit is spent fuzzing (no sanitizer: both crates forbid
# unsafe code; debug assertions on, so integer overflow is a crash)
(cd firmware_core && cargo +nightly fuzz build -s none -a --target-dir "$tdir")
(cd generator && cargo +nightly fuzz build -s none -a --target-dir "$tdir")

failed=()
summary=()
run() { # crate folder, target, dictionary (optional)
  local crate="$1" t="$2" dict="${3:-}"
  local log="$tdir/$t.log"
  local args=(-max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1)
  if [ -n "$dict" ]; then args+=(-dict="$root/$dict"); fi
  echo "--- $crate: $t ($secs s)"
  if (cd "$crate" && cargo +nightly fuzz run -s none -a --target-dir "$tdir" "$t" "$corpus/$t" -- "${args[@]}") >"$log" 2>&1; then
    :
  else
    failed+=("$t")
    tail -n 40 "$log"
  fi
  local runs
  runs=$(grep -aoE 'Done [0-9]+ runs' "$log" | grep -oE '[0-9]+' | tail -n 1 || true)
  summary+=("$(printf '%-14s %12s executions' "$t" "${runs:-?}")")
  echo "${summary[-1]}"
}
run firmware_core table_decode
run firmware_core table_body
run firmware_core frame_decode
run firmware_core evaluator
run generator at2 generator/fuzz/dict/at2.dict
run generator text generator/fuzz/dict/text.dict
run generator knet generator/fuzz/dict/knet.dict
run generator jma generator/fuzz/dict/jma.dict
run generator mseed
run generator checkpoint generator/fuzz/dict/checkpoint.dict

echo "=== fuzzing summary ($secs s per target)"
printf '%s\n' "${summary[@]}"
if [ "${#failed[@]}" -gt 0 ]; then
  echo "crash found by: ${failed[*]} (inputs in <crate>/fuzz/artifacts/<target>/)" >&2
  exit 1
fi
