# Sourced by deploy/fleet and tests/run: installs missing Debian packages and (re)builds
# what is stale. Ninja decides what is stale; a fresh clone gets a full build.
# Environment: COOPNAV_BUILD_DIR (default <repo>/build), COOPNAV_BUILD_TYPE (RelWithDebInfo).
coopnav_bootstrap() {
  local repo="$1"
  shift
  local build="${COOPNAV_BUILD_DIR:-$repo/build}"
  bash "$repo/deploy/install-deps.sh" >&2
  if [ ! -f "$build/build.ninja" ]; then
    cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${COOPNAV_BUILD_TYPE:-RelWithDebInfo}" >&2
  fi
  ninja -C "$build" "$@" >&2
}
