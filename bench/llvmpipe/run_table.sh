#!/usr/bin/env bash
# run_table.sh: issue 19's same-run table, ours against llvmpipe of Mesa 25 (fetched
# and unpacked privately by fetch_mesa.sh) and of the system's Mesa: every scene (toon,
# bump, env with the kept sky and with --no-sky-reuse, the sky drawn every frame), at
# 1920x1080 and 3840x2160, on 1 core (taskset -c 0, ours --threads 1, llvmpipe
# LP_NUM_THREADS=1: its main thread shares the core with its rasterizer thread) and on
# 2 cores (--threads 2, cpus 0-1). Each configuration is one bench_llvmpipe process per
# Mesa, Mesa 25's and the system's one after the other, whose renderers take turns:
# --turns 4 runs of 5 warm-up and 30 timed frames each, each renderer's fastest turn
# reported. Every record (a JSON line) carries the date, the commit, GL_RENDERER,
# GL_VERSION and the Mesa version; bench_llvmpipe's --expect-mesa refuses a run whose
# Mesa is not the one asked for. The records go to docs/llvmpipe_mesa25.jsonl (replaced
# when the run is complete) and their table (table.py) beside it as .md.
# A timing run needs an idle machine; --quick proves the setup works in seconds
# (64x36, 1 turn of 1 + 2 frames, to /tmp).
#
# Usage: bench/llvmpipe/run_table.sh [--quick] [--no-system] [--bench BIN] [--mesa-dir DIR]
#          [--out FILE.jsonl] [--turns N] [--frames N] [--warmup N] [--sizes "WxH ..."]
#          [--scenes "toon bump env"] [--cores "1 2"]
set -euo pipefail

die() {
  echo "run_table.sh: $*" >&2
  exit 1
}

repo="$(cd "$(dirname "$0")/../.." && pwd)"
bench="$repo/build/bench/llvmpipe/bench_llvmpipe"
mesa_dir="$repo/build/mesa25"
out="$repo/docs/llvmpipe_mesa25.jsonl"
turns=4 frames=30 warmup=5
sizes="1920x1080 3840x2160"
scene_list="toon bump env"
core_list="1 2"
system=1
need_value() { [ "$#" -ge 2 ] || die "option '$1' needs a value"; }
while [ "$#" -gt 0 ]; do
  case "$1" in
    --quick) sizes="64x36" turns=1 frames=2 warmup=1 out="/tmp/llvmpipe_quick.jsonl" ;;
    --no-system) system=0 ;;
    --bench | --mesa-dir | --out | --turns | --frames | --warmup | --sizes | --scenes | --cores)
      need_value "$@"
      case "$1" in
        --bench) bench="$2" ;;
        --mesa-dir) mesa_dir="$2" ;;
        --out) out="$2" ;;
        --turns) turns="$2" ;;
        --frames) frames="$2" ;;
        --warmup) warmup="$2" ;;
        --sizes) sizes="$2" ;;
        --scenes) scene_list="$2" ;;
        --cores) core_list="$2" ;;
      esac
      shift
      ;;
    -h | --help)
      sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'
      exit 0
      ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
  shift
done
[ -x "$bench" ] || die "no bench_llvmpipe at '$bench' (cmake --build build --target bench_llvmpipe)"
command -v taskset > /dev/null || die "'taskset' is missing (util-linux)"
cpus="$(nproc --all)"
for c in $core_list; do
  case "$c" in
    '' | *[!0-9]* | 0) die "--cores takes counts >= 1, given '$c'" ;;
  esac
  [ "$c" -le "$cpus" ] || die "--cores $c exceeds this machine's $cpus CPUs"
done
for s in $sizes; do
  [[ "$s" =~ ^[0-9]+x[0-9]+$ ]] || die "--sizes takes WxH sizes, given '$s'"
done

# Mesa 25's environment (fetched once, reused after), the system Mesa's version
mesa_env="$("$repo/bench/llvmpipe/fetch_mesa.sh" "$mesa_dir")" || exit 1
mesa25="${MESA_VERSION:-25.0.7}"
system_mesa="$(dpkg-query -W -f='${Version}' libegl-mesa0 2> /dev/null | sed 's/-.*//')"
[ "$system" -eq 0 ] || [ -n "$system_mesa" ] || die "the system has no Mesa EGL (libegl-mesa0); use --no-system"

mesa_lib="$(cd "$mesa_dir" && pwd)/root/usr/lib/x86_64-linux-gnu"
system_ld="$(tr ':' '\n' <<< "${LD_LIBRARY_PATH:-}" | { grep -vxF "$mesa_lib" || true; } | paste -sd: -)"

commit="$(git -C "$repo" rev-parse --short HEAD)"
git -C "$repo" diff --quiet HEAD -- || commit="$commit-dirty"
mkdir -p "$(dirname "$out")"
tmp="$out.partial"
: > "$tmp"

run_one() { # mesa cores scene size
  local mesa="$1" cores="$2" scene="$3" w="${4%x*}" h="${4#*x}"
  local args=(--scene "$scene" --width "$w" --height "$h" --threads "$cores" --turns "$turns" --frames "$frames"
    --warmup "$warmup" --ours seed --tag "commit=$commit")
  [ "$scene" = env ] && args+=(--ours no-sky-reuse)
  echo "run_table.sh: Mesa $mesa, $scene ${w}x$h, $cores core(s)" >&2
  if [ "$mesa" = "$mesa25" ]; then
    (eval "$mesa_env" && exec taskset -c "0-$((cores - 1))" "$bench" "${args[@]}" --expect-mesa "$mesa") >> "$tmp"
  else # the system's Mesa: none of fetch_mesa.sh's environment, should the caller have it
    env -u __EGL_VENDOR_LIBRARY_FILENAMES -u LIBGL_DRIVERS_PATH -u GBM_BACKENDS_PATH -u DRIRC_CONFIGDIR \
      LD_LIBRARY_PATH="$system_ld" taskset -c "0-$((cores - 1))" "$bench" "${args[@]}" --expect-mesa "$mesa" >> "$tmp"
  fi
}

for scene in $scene_list; do
  for size in $sizes; do
    for cores in $core_list; do
      run_one "$mesa25" "$cores" "$scene" "$size" || die "bench_llvmpipe failed (Mesa $mesa25, $scene $size, $cores cores)"
      if [ "$system" -eq 1 ]; then
        run_one "$system_mesa" "$cores" "$scene" "$size" ||
          die "bench_llvmpipe failed (Mesa $system_mesa, $scene $size, $cores cores)"
      fi
    done
  done
done
mv "$tmp" "$out"
python3 "$repo/bench/llvmpipe/table.py" "$out" > "${out%.jsonl}.md"
echo "run_table.sh: $(wc -l < "$out") records in $out, the table in ${out%.jsonl}.md" >&2
