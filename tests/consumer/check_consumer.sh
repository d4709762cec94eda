#!/usr/bin/env bash
# biodyn as a package for another CMake project (tests/consumer, with its own
# model file spring_mass.yaml).
#   install:      cmake --install into a temporary prefix, then the consumer
#                 through find_package(biodyn 0.1); the installed CLI loads
#                 the consumer's model file with the installed generator.
#   subdirectory: the consumer with add_subdirectory(biodyn): only the
#                 libraries are built, the parent's build type is left alone.
# Usage: check_consumer.sh ROUTE BIODYN_SOURCE BIODYN_BUILD CMAKE BIODYN_GEN
set -euo pipefail
route=$1 src=$2 build=$3 cmake=$4 gen=$5
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
start=$SECONDS
case $route in
install)
  "$cmake" --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log"
  for f in bin/biodyn bin/biodyn-gen include/biodyn/model.hpp include/biodyn/optimal_control.hpp \
           lib/cmake/biodyn/biodynConfig.cmake lib/cmake/biodyn/biodynConfigVersion.cmake \
           lib/cmake/biodyn/BiodynModels.cmake; do
    [ -e "$tmp/prefix/$f" ] || fail "cmake --install did not install $f"
  done
  ls "$tmp/prefix"/lib*/libbiodyn_runtime.a "$tmp/prefix"/lib*/libbiodyn_optimize.a >/dev/null ||
    fail "cmake --install did not install the libraries"
  "$cmake" -S "$src/tests/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$tmp/prefix" "${launcher[@]}" >"$tmp/configure.log" || { cat "$tmp/configure.log"; fail "configure"; }
  # A version the package does not provide is refused.
  if "$cmake" -S "$src/tests/consumer" -B "$tmp/too_new" -G Ninja -DBIODYN_REQUIRED_VERSION=0.2 \
       -DCMAKE_PREFIX_PATH="$tmp/prefix" >"$tmp/too_new.log" 2>&1; then
    fail "find_package(biodyn 0.2) accepted version 0.1"
  fi
  grep -q "biodyn" "$tmp/too_new.log" || fail "find_package(biodyn 0.2): no message naming biodyn"
  ;;
subdirectory)
  # No build type given: biodyn must not set one in the parent's cache.
  "$cmake" -S "$src/tests/consumer" -B "$tmp/consumer" -G Ninja -DBIODYN_SOURCE_DIR="$src" \
    -DBIODYN_GENERATOR="$gen" "${launcher[@]}" >"$tmp/configure.log" || { cat "$tmp/configure.log"; fail "configure"; }
  grep -q '^CMAKE_BUILD_TYPE:STRING=$' "$tmp/consumer/CMakeCache.txt" ||
    fail "biodyn set the parent's $(grep '^CMAKE_BUILD_TYPE' "$tmp/consumer/CMakeCache.txt")"
  for target in biodyn study_picture biodyn_analysis dynamics_test kernel_bench biodyn_models; do
    if ninja -C "$tmp/consumer" -t query "$target" >/dev/null 2>&1; then fail "the subproject defines $target"; fi
  done
  "$cmake" -S "$src/tests/consumer" -B "$tmp/consumer" -DCMAKE_BUILD_TYPE=Release >/dev/null
  ;;
*) fail "unknown route '$route'" ;;
esac
"$cmake" --build "$tmp/consumer" >"$tmp/build.log" || { tail -30 "$tmp/build.log"; fail "build"; }
echo "consumer_$route: configured and built in $((SECONDS - start)) s ($(grep -c '^\[' "$tmp/build.log") steps)"
"$tmp/consumer/consumer" || fail "the consumer's program failed"
if [ "$route" = install ]; then
  # The installed CLI loads a model file with the installed generator.
  out=$(BIODYN_CACHE_DIR=$tmp/cache "$tmp/prefix/bin/biodyn" eval "$src/tests/consumer/spring_mass.yaml" --q x=0.1 2>&1) ||
    fail "installed biodyn eval spring_mass.yaml: $out"
  echo "$out" | grep -q "spring_mass" || fail "installed biodyn eval: $out"
fi
echo "consumer_$route: passed in $((SECONDS - start)) s"
