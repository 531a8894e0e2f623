#!/usr/bin/env bash
# fetch_mesa.sh: puts the newest llvmpipe Debian ships (Mesa 25.0.7, bookworm-backports)
# into a private folder for bench_llvmpipe, installing nothing: `apt-get download` with
# an apt configuration of its own (its sources list, state, cache and lists under the
# folder, so the system's apt is neither read nor changed), `dpkg -x` of each package,
# and a glvnd EGL vendor file naming the unpacked libEGL_mesa.so.0 by absolute path.
# The packages: Mesa's EGL (libegl-mesa0), libgallium (mesa-libgallium, which holds
# llvmpipe and, since Mesa 24.3, the GL API dispatch libglapi-mesa used to ship),
# libgbm1 (libEGL_mesa links it), libgl1-mesa-dri (the DRI driver names, links of
# libdril), and libdrm 2.4.123 from backports because Mesa 25 needs libdrm >= 2.4.121
# and bookworm has 2.4.114. Mesa 25.0.7 of bookworm-backports is built against
# bookworm's libllvm15, which must be installed (it is, with bookworm's Mesa 22); every
# unpacked library is checked to resolve. For benchmarking only: CI never runs it.
#
# Usage: bench/llvmpipe/fetch_mesa.sh [--force] [DIR]   (DIR defaults to build/mesa25)
# Prints the environment to run a program against it (`export` lines on stdout, also
# written to DIR/env.sh):
#   eval "$(bench/llvmpipe/fetch_mesa.sh)" && build/bench/llvmpipe/bench_llvmpipe ...
# Idempotent: a complete DIR (the same versions) is checked and reused, not fetched
# again; --force fetches and unpacks afresh. MESA_VERSION (default 25.0.7) is the
# upstream version the backports packages must have.
set -euo pipefail

die() {
  echo "fetch_mesa.sh: $*" >&2
  exit 1
}

force=0
dir=""
for arg in "$@"; do
  case "$arg" in
    --force) force=1 ;;
    -h | --help)
      sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'
      exit 0
      ;;
    -*) die "unknown option '$arg' (allowed: --force, --help, and a target folder)" ;;
    *)
      [ -z "$dir" ] || die "one target folder allowed, given '$dir' and '$arg'"
      dir="$arg"
      ;;
  esac
done
repo="$(cd "$(dirname "$0")/../.." && pwd)"
dir="${dir:-$repo/build/mesa25}"
want="${MESA_VERSION:-25.0.7}"
suite="bookworm-backports"
mesa_pkgs=(libegl-mesa0 mesa-libgallium libgbm1 libgl1-mesa-dri)
drm_pkgs=(libdrm2 libdrm-amdgpu1 libdrm-intel1)
drm_min="2.4.121"

for tool in apt-get apt-cache dpkg dpkg-deb ldd; do
  command -v "$tool" > /dev/null || die "'$tool' is missing (a Debian system with apt and dpkg is needed)"
done
[ "$(dpkg --print-architecture)" = amd64 ] || die "only amd64 is supported, this system is $(dpkg --print-architecture)"
mkdir -p "$dir" || die "cannot create the target folder '$dir'"
dir="$(cd "$dir" && pwd)"
root="$dir/root"
lib="$root/usr/lib/x86_64-linux-gnu"
stamp="$dir/complete"

# The environment: glvnd picks the vendor file, the dynamic loader the unpacked
# libraries (libgallium, libgbm, libdrm) before the system's, Mesa its drivers and
# drirc from the folder; llvmpipe, never a GPU.
write_env() {
  cat > "$dir/egl_vendor.json" << EOF
{
    "file_format_version" : "1.0.0",
    "ICD" : {
        "library_path" : "$lib/libEGL_mesa.so.0"
    }
}
EOF
  cat > "$dir/env.sh" << EOF
export __EGL_VENDOR_LIBRARY_FILENAMES='$dir/egl_vendor.json'
export LD_LIBRARY_PATH='$lib'\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}
export LIBGL_DRIVERS_PATH='$lib/dri'
export GBM_BACKENDS_PATH='$lib/gbm'
export DRIRC_CONFIGDIR='$root/usr/share/drirc.d'
export GALLIUM_DRIVER=llvmpipe
export LIBGL_ALWAYS_SOFTWARE=1
EOF
}

# Every unpacked shared library resolves (libLLVM-15 and the X/wayland client
# libraries from the system, the rest from the folder).
check_libs() {
  local f missing
  for f in "$lib/libEGL_mesa.so.0" "$lib"/libgallium-*.so "$lib/libgbm.so.1" "$lib/dri/swrast_dri.so"; do
    [ -e "$f" ] || die "'$f' is missing after unpacking (run with --force)"
    missing="$(LD_LIBRARY_PATH="$lib" ldd "$f" | awk '/not found/ {print $1}' | sort -u | tr '\n' ' ')"
    [ -z "$missing" ] || die "$(basename "$f") needs ${missing% } which the system lacks (Mesa $want of $suite needs bookworm's libllvm15: apt-get install libllvm15)"
  done
}

if [ "$force" -eq 0 ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  check_libs
  write_env
  echo "fetch_mesa.sh: Mesa $want already in $dir" >&2
  cat "$dir/env.sh"
  exit 0
fi
rm -f "$stamp"

# A private apt: its own sources list, status (empty: nothing counts as installed),
# lists and cache; the system's keyring verifies the archive's signature.
apt_dir="$dir/apt"
mkdir -p "$apt_dir/state/lists/partial" "$apt_dir/cache/archives/partial" "$dir/debs"
echo "deb http://deb.debian.org/debian $suite main" > "$apt_dir/sources.list"
: > "$apt_dir/state/status"
apt_opts=(-o "Dir::Etc::SourceList=$apt_dir/sources.list" -o "Dir::Etc::SourceParts=/nonexistent"
  -o "Dir::State=$apt_dir/state" -o "Dir::State::status=$apt_dir/state/status"
  -o "Dir::Cache=$apt_dir/cache" -o "Debug::NoLocking=1" -o "APT::Sandbox::User=$(id -un)")
echo "fetch_mesa.sh: reading $suite's package list" >&2
apt-get -qq "${apt_opts[@]}" update > "$apt_dir/update.log" 2>&1 ||
  die "apt-get update of $suite failed ($(grep -m1 -E '^(E|W):' "$apt_dir/update.log" || echo "see $apt_dir/update.log"))"

candidate() {
  apt-cache "${apt_opts[@]}" policy "$1" | awk '/Candidate:/ {print $2}'
}
pins=()
for p in "${mesa_pkgs[@]}"; do
  v="$(candidate "$p")"
  case "$v" in
    "$want"-*) pins+=("$p=$v") ;;
    "" | "(none)") die "$suite has no package $p" ;;
    *) die "$suite's $p is version $v, expected $want-* (set MESA_VERSION to accept another)" ;;
  esac
done
for p in "${drm_pkgs[@]}"; do
  v="$(candidate "$p")"
  { [ -n "$v" ] && [ "$v" != "(none)" ]; } || die "$suite has no package $p"
  dpkg --compare-versions "$v" ge "$drm_min" || die "$suite's $p is version $v, Mesa $want needs >= $drm_min"
  pins+=("$p=$v")
done

echo "fetch_mesa.sh: downloading ${pins[*]}" >&2
rm -f "$dir"/debs/*.deb
(cd "$dir/debs" && apt-get -qq "${apt_opts[@]}" download "${pins[@]}") > "$apt_dir/download.log" 2>&1 ||
  die "apt-get download failed ($(grep -m1 -E '^(E|W):' "$apt_dir/download.log" || echo "see $apt_dir/download.log"))"
rm -rf "$root"
mkdir -p "$root"
for deb in "$dir"/debs/*.deb; do
  dpkg -x "$deb" "$root" || die "dpkg -x of '$deb' failed"
done
# the unpacked libraries are those versions
compgen -G "$lib/libgallium-$want-*.so" > /dev/null ||
  die "no libgallium-$want-*.so in the unpacked packages"
check_libs
write_env
echo "$want" > "$stamp"
echo "fetch_mesa.sh: Mesa $want of $suite unpacked in $dir" >&2
cat "$dir/env.sh"
