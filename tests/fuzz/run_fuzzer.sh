#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (one per reader: scenario JSON, policy, checkpoint,
# record; and the bid decoder) with clang, libFuzzer, ASan and UBSan in a build directory of their
# own, seeds each with the shipped inputs, replays the kept regression inputs, then fuzzes each
# target for SECONDS. Exits non-zero on the first crash, leak, timeout or memory blow-up, leaving
# the input in BUILD_DIR/crashes/ (fix it and keep it under tests/fuzz/regressions/TARGET/).
#   tests/fuzz/run_fuzzer.sh [SECONDS] [BUILD_DIR] [TOOLS_BIN]
# SECONDS: per target (default 60; 0: only run the corpus and regression inputs once). TOOLS_BIN: a normal build's bin/ (default build/bin); its
# tacc_launch and tacc_trainer write the record and checkpoint seeds (without them those two
# targets start from the regression inputs alone).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
seconds="${1:-60}"
out="${2:-$root/build/fuzz}"
tools="${3:-$root/build/bin}"
targets=(scenario_fuzz policy_fuzz record_fuzz checkpoint_fuzz bid_message_fuzz)

launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# Warnings are gcc's business (the main build); clang's differ and would only stop the fuzzing.
cmake -S "$root" -B "$out" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -w" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DTACC_BUILD_TESTS=OFF -DTACC_FUZZ=ON -DTACC_PYTHON=OFF -DTACC_WERROR=OFF "${launcher[@]}" >/dev/null
cmake --build "$out" -j "${TACC_JOBS:-2}" --target "${targets[@]}"

# Seed corpora: the shipped scenarios and policies, a record and a checkpoint made from the
# shipped scenario by the normal build's tools, one bid message.
seeds="$out/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{scenario_fuzz,policy_fuzz,record_fuzz,checkpoint_fuzz,bid_message_fuzz}
cp "$root"/launch/scenarios/*.json "$seeds/scenario_fuzz/"
cp "$root"/launch/policies/*.pb "$seeds/policy_fuzz/"
scenario="$root/launch/scenarios/sar_10uav_20tasks.json"
if [ -x "$tools/tacc_launch" ]; then
  for frames in 5 40; do
    "$tools/tacc_launch" --scenario "$scenario" --nodes virtual --frames "$frames" \
      --out "$seeds/run_$frames" --quiet >/dev/null 2>&1 &&
      cp "$seeds/run_$frames/record.pb" "$seeds/record_fuzz/sar_${frames}_frames.pb" || true
  done
fi
if [ -x "$tools/tacc_trainer" ]; then
  "$tools/tacc_trainer" --scenario "$scenario" --out "$seeds/train" --iterations 1 \
    --checkpoint-every 1 --episodes-per-iteration 1 >/dev/null 2>&1 &&
    cp "$seeds/train/checkpoint.pb" "$seeds/checkpoint_fuzz/" || true
fi
# Limits bytes (10 agents, 20 tasks) followed by one valid ACBBA message.
printf '\x09\x13\x7a\x01\x02\x00\x01\x00\x03\x00\x01\x00\x00\x00\x00\x3f\x05\x00\x00\x00' \
  > "$seeds/bid_message_fuzz/acbba_one_entry"

mkdir -p "$out/crashes"
for t in "${targets[@]}"; do
  corpus="$out/corpus/$t"
  mkdir -p "$corpus"
  cp "$seeds/$t"/* "$corpus/" 2>/dev/null || true
  opts=(-rss_limit_mb=2048 -timeout=10 -artifact_prefix="$out/crashes/$t-")
  regressions=("$root/tests/fuzz/regressions/$t"/*)
  if [ -e "${regressions[0]}" ]; then
    "$out/bin/$t" "${opts[@]}" "${regressions[@]}" >/dev/null 2>&1 ||
      { echo "fuzz: $t fails on a kept regression input" >&2; exit 1; }
    cp "${regressions[@]}" "$corpus/"
  fi
  echo "fuzz: $t for ${seconds}s ($(ls "$corpus" | wc -l) inputs in the corpus)" >&2
  if [ "$seconds" -gt 0 ]; then run=(-max_total_time="$seconds"); else run=(-runs=0); fi
  if ! "$out/bin/$t" "${opts[@]}" "${run[@]}" -print_final_stats=1 "$corpus" \
      > "$out/$t.log" 2>&1; then
    tail -n 40 "$out/$t.log" >&2
    echo "fuzz: $t FAILED; the input is in $out/crashes/" >&2
    exit 1
  fi
  grep -E "^stat::number_of_executed_units|^Done" "$out/$t.log" | sed "s/^/fuzz: $t: /" >&2 || true
done
echo "fuzz: all ${#targets[@]} targets ran ${seconds}s each without a finding" >&2
