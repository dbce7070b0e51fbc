#!/usr/bin/env bash
# The package test: installs the build into a temporary prefix, builds examples/
# against it with find_package(mpuface) in a fresh Ninja build, and runs the C and the C++
# example on a tiny built-in dataset made by the installed `mpuface synth`: enrolling the
# frontal1 scans, each must rank the mate of a frontal2 probe first.
#   tests/package_test.sh BUILD_DIR SOURCE_DIR [CMAKE] [C_COMPILER] [CXX_COMPILER]
set -euo pipefail
build=$1 source=$2 cmake=${3:-cmake}
work=$(mktemp -d "${TMPDIR:-/tmp}/mpuface_package.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
step() { echo "== $*"; }

step "install into $prefix"
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log" || {
  cat "$work/install.log"
  exit 1
}
lib=$(ls "$prefix"/lib*/libmpuface.so)
for f in include/mpuface/mpuface.h include/mpuface/engine.hpp include/mpuface/scan.hpp \
  include/mpuface/scan_options.hpp \
  bin/mpuface; do
  [[ -e $prefix/$f ]] || { echo "not installed: $f"; exit 1; }
done
# Only the public API is exported: C functions mpuface_*, C++ names in namespace mpuface.
exported=$(nm -D --defined-only "$lib" | awk '{print $3}')
leaked=$(grep -v '^mpuface_' <<<"$exported" | c++filt | grep -v '^mpuface::' || true)
[[ -z $leaked ]] || { echo "libmpuface.so exports internals:"; echo "$leaked" | head; exit 1; }
echo "libmpuface.so: $(wc -l <<<"$exported") exported symbols, $(stat -L -c %s "$lib") bytes"

step "build examples/ against the installed package"
compilers=()
[[ -n ${4:-} ]] && compilers+=("-DCMAKE_C_COMPILER=$4")
[[ -n ${5:-} ]] && compilers+=("-DCMAKE_CXX_COMPILER=$5")
"$cmake" -S "$source/examples" -B "$work/examples" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" -DMPUFACE_EXAMPLES_WERROR=ON "${compilers[@]}" >"$work/cfg.log" || {
  cat "$work/cfg.log"
  exit 1
}
"$cmake" --build "$work/examples"
# The examples run against the installed library, not the build tree's.
# ldd's output is captured first: `ldd | grep -q` under pipefail fails whenever grep quits
# early and ldd dies of SIGPIPE.
for exe in identify_c identify_cpp; do
  libs=$(ldd "$work/examples/$exe")
  grep -q "$prefix/lib.*/libmpuface.so" <<<"$libs" || {
    echo "$exe does not load $prefix's libmpuface.so:"
    echo "$libs"
    exit 1
  }
done

step "a 3-subject built-in dataset"
"$prefix/bin/mpuface" synth --subjects 3 --seed 5 --format ply --categories frontal1,frontal2 \
  --out "$work/data" 2>&1 | tail -n 1
gallery=()
for n in 1 2 3; do gallery+=("cara$n=$work/data/cara${n}_frontal1.ply"); done

for exe in identify_c identify_cpp; do
  step "$exe"
  out=$("$work/examples/$exe" "$work/$exe.db" "$work/data/cara2_frontal2.ply" "${gallery[@]}")
  echo "$out"
  grep -Eq '^ +1\. cara2 ' <<<"$out" || { echo "$exe: the mate cara2 is not at rank 1"; exit 1; }
  grep -q '^gallery: 3 subjects, 3 templates$' <<<"$out" || { echo "$exe: gallery size"; exit 1; }
done
# A failure is reported with its status and message, and the exit status says so.
if "$work/examples/identify_c" "$work/identify_c.db" "$work/data/cara1_frontal2.ply" \
  "cara1=$work/data/nowhere.ply" >"$work/err.log" 2>&1; then
  echo "identify_c succeeded on a missing file"
  exit 1
fi
grep -q 'I/O error: .*nowhere.ply' "$work/err.log" || { cat "$work/err.log"; exit 1; }
echo "package test passed"
