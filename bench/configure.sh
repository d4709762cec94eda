# Sourced by the benchmark scripts: configure_build BUILD [CMAKE_ARGS...]
# configures BUILD (Release, Ninja) for the source tree $src, keeping an
# existing cache (and its options) but applying CMAKE_ARGS.
configure_build() {
  local build=$1
  shift
  if [[ -f "$build/CMakeCache.txt" ]]; then
    cmake -S "$src" -B "$build" "$@" >/dev/null
  else
    cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  fi
}
