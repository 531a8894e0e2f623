#!/usr/bin/env bash
# llvmpipe_scripts_test.sh: the llvmpipe comparison's scripts without the network or
# a GL: fetch_mesa.sh and run_table.sh reject bad arguments with one line and exit 1
# before fetching anything, fetch_mesa.sh refuses a folder marked complete whose
# libraries are missing, and table.py puts two Mesa versions' records of one
# configuration in one row, newest Mesa first, with the same-run ratios. Exit 77
# (ctest: skipped) when python3 is missing, after the shell checks.
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
fetch="$src/bench/llvmpipe/fetch_mesa.sh"
table="$src/bench/llvmpipe/table.py"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

fail() {
  echo "llvmpipe_scripts_test: $*" >&2
  exit 1
}
# rejected WORD CMD...: CMD exits 1 with one line on stderr naming WORD, nothing on stdout
rejected() {
  local word="$1" rc=0
  shift
  "$@" > "$tmp/out" 2> "$tmp/err" || rc=$?
  [ "$rc" -eq 1 ] || fail "'$*' exited $rc, expected 1"
  [ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "'$*' printed $(wc -l < "$tmp/err") error lines, expected 1"
  grep -qF -- "$word" "$tmp/err" || fail "'$*': the error '$(cat "$tmp/err")' does not name '$word'"
  [ ! -s "$tmp/out" ] || fail "'$*' printed on stdout"
}

rejected "--bogus" "$fetch" --bogus
rejected "$tmp/b" "$fetch" "$tmp/a" "$tmp/b"
# a folder marked complete is checked, not fetched again
mkdir -p "$tmp/mesa"
echo "25.0.7" > "$tmp/mesa/complete"
rejected "libEGL_mesa.so.0" env MESA_VERSION=25.0.7 "$fetch" "$tmp/mesa"

run_table="$src/bench/llvmpipe/run_table.sh"
rejected "/nonexistent/bench" "$run_table" --bench /nonexistent/bench
rejected "--frobnicate" "$run_table" --frobnicate
rejected "--cores" "$run_table" --bench /bin/true --cores 0
rejected "'1920'" "$run_table" --bench /bin/true --sizes 1920
rejected "--turns" "$run_table" --turns

if ! command -v python3 > /dev/null; then
  echo "llvmpipe_scripts_test: python3 not found: table.py skipped"
  exit 77
fi
# one configuration against Mesa 25 and 22, another only against 22; a repeated
# record replaces the earlier one
rec() { # mesa ours_ms llvmpipe_ms threads
  printf '{"date":"2026-12-22T12:00:00Z","commit":"abc1234","scene":"bump","width":1920,"height":1080,"threads":%s,' "$4"
  printf '"cpus":"0-1","frames":30,"warmup":5,"timing":"turns","turns":4,"gl_renderer":"llvmpipe (LLVM 15.0.6, 256 bits)",'
  printf '"mesa_version":"%s","ours_setting":"seed","ours_ms_median":%s,"llvmpipe_ms_median":%s,"frac_within_4":0.99993}\n' \
    "$1" "$2" "$3"
}
{
  rec 22.3.6 11 99 2
  rec 22.3.6 10 20 2
  rec 25.0.7-2~bpo12+1 10 25 2
  rec 22.3.6 8 32 1
} > "$tmp/records.jsonl"
python3 "$table" "$tmp/records.jsonl" > "$tmp/table.md"
grep -qxF '| scene | size | threads (cpus) | ours ms (vs 25.0.7) | llvmpipe 25.0.7 ms | ratio | within 4/255 | ours ms (vs 22.3.6) | llvmpipe 22.3.6 ms | ratio | within 4/255 |' "$tmp/table.md" ||
  fail "table.py's header: $(sed -n 3p "$tmp/table.md")"
grep -qxF '| bump | 1920x1080 | 2 (0-1) | 10.00 | 25.00 | 2.50 | 0.9999 | 10.00 | 20.00 | 2.00 | 0.9999 |' "$tmp/table.md" ||
  fail "table.py's 2-thread row: $(grep -F '| 2 (' "$tmp/table.md")"
grep -qxF '| bump | 1920x1080 | 1 (0-1) |  |  |  |  | 8.00 | 32.00 | 4.00 | 0.9999 |' "$tmp/table.md" ||
  fail "table.py's 1-thread row: $(grep -F '| 1 (' "$tmp/table.md")"
[ "$(grep -c '^| bump' "$tmp/table.md")" -eq 2 ] || fail "table.py printed $(grep -c '^| bump' "$tmp/table.md") rows, expected 2"
# the 1-thread row before the 2-thread one
[ "$(grep '^| bump' "$tmp/table.md" | head -1 | cut -d'|' -f4)" = " 1 (0-1) " ] || fail "table.py's rows are out of order"
echo '{"scene":"toon"}' > "$tmp/bad.jsonl"
rc=0
python3 "$table" "$tmp/bad.jsonl" > /dev/null 2> "$tmp/err" || rc=$?
[ "$rc" -ne 0 ] || fail "table.py accepted a record without its fields"
grep -qF 'line 1 is not a bench_llvmpipe record' "$tmp/err" || fail "table.py's error: $(cat "$tmp/err")"
echo "llvmpipe_scripts_test: passed"
