#!/usr/bin/env bash
# same_bytes.sh: renders every scene in every mode with one raster-render binary, or
# compares two such runs byte for byte. A change that is not meant to change pixels
# runs it against the commit before it:
#
#   tests/same_bytes.sh render BIN DIR        # DIR/<case>.png and .exr for every case
#   tests/same_bytes.sh compare DIR_A DIR_B   # one line per differing case; exit 1 if any
#   tests/same_bytes.sh pixels DIR_A DIR_B    # the same pixels (PNG) and R, G, B, A (EXR),
#                                             # for a change meant to alter only metadata or Z
#   tests/same_bytes.sh commit REV [BIN]      # builds REV in a temporary worktree, renders
#                                             # both, compares (BIN: default build/scenes/raster-render)
#   tests/same_bytes.sh pair BIN_A BIN_B      # renders with both binaries (temporary dirs), compares
#
# SIZE (default 320x180) and the case list below set what is covered; SAME_BYTES_FULL=1
# adds 1920x1080 seed frames of each scene, SAME_BYTES_QUICK=1 keeps a short list (a
# few modes of each scene, PNG on 1 thread and EXR on 2: the ctest lanes_same_bytes, 8
# against 16 lanes). Cases are rendered on 1 and 2 threads.
set -euo pipefail

SIZE="${SIZE:-320x180}"
W="${SIZE%x*}"
H="${SIZE#*x}"

# name|options (every scene gets each mode that applies to it)
cases() {
  local s
  if [ "${SAME_BYTES_QUICK:-0}" = 1 ]; then
    for s in toon bump env; do
      echo "$s-seed|--scene $s"
      echo "$s-spp4-adaptive-lineaa|--scene $s --spp 4 --adaptive --line-aa"
      echo "$s-deferred-fastrsqrt|--scene $s --shading deferred --fast-rsqrt"
      echo "$s-ref|--scene $s --quality reference --spp 4"
    done
    echo "bump-fastall|--scene bump --fast-pow --fast-rsqrt --fast-log2 --filter bilinear"
    echo "env-fastall|--scene env --fast-pow --fast-rsqrt --fast-log2 --filter bilinear"
    return
  fi
  for s in toon bump env; do
    echo "$s-seed|--scene $s"
    echo "$s-t2|--scene $s --time 2.5"
    echo "$s-nohelpers|--scene $s --no-helpers --time 1"
    echo "$s-ref|--scene $s --quality reference --spp 4"
    echo "$s-spp4|--scene $s --spp 4"
    echo "$s-spp9-adaptive|--scene $s --spp 9 --adaptive"
    echo "$s-spp4-adaptive-t60|--scene $s --spp 4 --adaptive --adaptive-threshold 60"
    echo "$s-lineaa|--scene $s --line-aa"
    echo "$s-lineaa-spp4|--scene $s --line-aa --spp 4"
    echo "$s-forward|--scene $s --shading forward"
    echo "$s-deferred|--scene $s --shading deferred"
    echo "$s-fastrsqrt|--scene $s --fast-rsqrt"
    echo "$s-frames3|--scene $s --frames 3 --time 0.5"
  done
  for s in bump env; do
    echo "$s-nearest|--scene $s --filter nearest"
    echo "$s-bilinear|--scene $s --filter bilinear"
    echo "$s-fastpow|--scene $s --fast-pow"
    echo "$s-fastlog2|--scene $s --fast-log2"
    echo "$s-fastall|--scene $s --fast-pow --fast-rsqrt --fast-log2 --filter bilinear"
  done
  echo "bump-tex64|--scene bump --texture-size 64"
  echo "env-cube128|--scene env --cube-size 128"
  echo "env-adaptivecube|--scene env --adaptive-cube"
  echo "env-noskyreuse|--scene env --no-sky-reuse --frames 2"
  echo "env-noskyresample|--scene env --no-sky-resample"
  echo "env-noskyboth|--scene env --no-sky-reuse --no-sky-resample"
  if [ "${SAME_BYTES_FULL:-0}" = 1 ]; then
    for s in toon bump env; do echo "$s-1080|--scene $s --width 1920 --height 1080 --time 1"; done
  fi
}

render() {
  local bin="$1" dir="$2" line name opts t ext size
  mkdir -p "$dir"
  while IFS= read -r line; do
    name="${line%%|*}"
    opts="${line#*|}"
    size="--width $W --height $H"
    [[ "$opts" == *--width* ]] && size=""
    for t in 1 2; do
      for ext in png exr; do
        # the short list: PNG on 1 thread, EXR (float colour, depth) on 2
        if [ "${SAME_BYTES_QUICK:-0}" = 1 ] && [ "$t$ext" = 1exr -o "$t$ext" = 2png ]; then
          continue
        fi
        # shellcheck disable=SC2086
        if [[ "$opts" == *--frames* ]]; then
          "$bin" $opts $size --threads "$t" --out "$dir/$name-t$t-###.$ext" > /dev/null
        else
          "$bin" $opts $size --threads "$t" --out "$dir/$name-t$t.$ext" > /dev/null
        fi
      done
    done
  done < <(cases)
  # the textures in use (procedural bricks and sky at two sizes)
  "$bin" --dump-textures "$dir/textures" > /dev/null
  "$bin" --dump-textures "$dir/textures-64" --texture-size 64 > /dev/null
}

# OpenImageIO writes the time of writing into every EXR (OpenEXR's capDate string
# attribute, "YYYY:MM:DD hh:mm:ss") unless given one: raster-render's EXRs carry an
# empty capDate since issue 18 (the same bytes every run), older binaries' do not, so
# two EXRs are the same when that is all that differs.
same_but_capdate() {
  local a="$1" b="$2" off
  [[ "$a" == *.exr ]] || return 1
  [ "$(stat -c %s "$a")" = "$(stat -c %s "$b")" ] || return 1
  off="$(grep -obUa -m1 'capDate' "$a" | head -1 | cut -d: -f1)"
  [ -n "$off" ] && [ "$off" = "$(grep -obUa -m1 'capDate' "$b" | head -1 | cut -d: -f1)" ] || return 1
  # name + NUL (8), "string" + NUL (7), the size (4), then the 19 characters; cmp -l
  # counts bytes from 1
  { cmp -l "$a" "$b" || true; } | awk -v lo=$((off + 20)) -v hi=$((off + 38)) '$1 < lo || $1 > hi { bad = 1 } END { exit bad }'
}

compare() {
  local a="$1" b="$2" n=0 bad=0 f rel
  while IFS= read -r f; do
    rel="${f#"$a"/}"
    n=$((n + 1))
    if [ ! -f "$b/$rel" ]; then
      echo "missing in $b: $rel"; bad=$((bad + 1))
    elif ! cmp -s "$f" "$b/$rel" && ! same_but_capdate "$f" "$b/$rel"; then
      echo "differs: $rel"; bad=$((bad + 1))
    fi
  done < <(find "$a" -type f | sort)
  while IFS= read -r f; do
    rel="${f#"$b"/}"
    [ -f "$a/$rel" ] || { echo "missing in $a: $rel"; bad=$((bad + 1)); }
  done < <(find "$b" -type f | sort)
  echo "$n files compared, $bad differ"
  [ "$bad" -eq 0 ]
}

# pixels A B: every PNG of A has the same pixels in B, every EXR the same R, G, B, A.
pixels() {
  local a="$1" b="$2" n=0 bad=0 f rel tmp
  tmp="$(mktemp -d)"
  while IFS= read -r f; do
    rel="${f#"$a"/}"
    n=$((n + 1))
    if [[ "$f" == *.exr ]]; then
      oiiotool "$f" --ch R,G,B,A -o "$tmp/a.exr" && oiiotool "$b/$rel" --ch R,G,B,A -o "$tmp/b.exr" &&
        idiff -q -fail 0 -failpercent 0 -warn 0 "$tmp/a.exr" "$tmp/b.exr" > /dev/null ||
        { echo "pixels differ: $rel"; bad=$((bad + 1)); }
    else
      idiff -q -fail 0 -failpercent 0 -warn 0 "$f" "$b/$rel" > /dev/null || { echo "pixels differ: $rel"; bad=$((bad + 1)); }
    fi
  done < <(find "$a" -type f | sort)
  rm -rf "$tmp"
  echo "$n files checked, $bad with different pixels"
  [ "$bad" -eq 0 ]
}

case "${1:-}" in
  render) render "$2" "$3" ;;
  compare) compare "$2" "$3" ;;
  pixels) pixels "$2" "$3" ;;
  pair)
    tmp="$(mktemp -d)"
    trap 'rm -rf "$tmp"' EXIT
    render "$2" "$tmp/a"
    render "$3" "$tmp/b"
    compare "$tmp/a" "$tmp/b"
    ;;
  commit)
    rev="$2"
    bin="${3:-build/scenes/raster-render}"
    root="$(git rev-parse --show-toplevel)"
    tmp="$(mktemp -d)"
    trap 'git -C "$root" worktree remove --force "$tmp/src" > /dev/null 2>&1 || true; rm -rf "$tmp"' EXIT
    git -C "$root" worktree add --detach "$tmp/src" "$rev" > /dev/null
    cmake -S "$tmp/src" -B "$tmp/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DRASTER_BUILD_TESTS=OFF \
      -DRASTER_BUILD_BENCH=OFF > /dev/null
    cmake --build "$tmp/build" --target raster-render > /dev/null
    render "$tmp/build/scenes/raster-render" "$tmp/a"
    render "$bin" "$tmp/b"
    compare "$tmp/a" "$tmp/b"
    ;;
  *)
    sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
