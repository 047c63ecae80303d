#!/usr/bin/env bash
# PolyIso set-up script for a fresh Debian 12 machine (run as root, or with sudo available).
#   ./polyiso.sh run    install what is missing, build, and start the demo on its built-in default
#                       scene (headless: render that scene under Xvfb to polyiso-demo.png)
#   ./polyiso.sh test   install what is missing, build, and run the whole test suite
# Environment: BUILD_DIR (default: build), JOBS (default: number of cores).
set -euo pipefail
cd "$(dirname "$0")"

BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}

# Debian packages PolyIso needs to build, test and run headless (see README "Dependencies").
PACKAGES=(
  cmake ninja-build g++ pkg-config
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev qt6-tools-dev qt6-tools-dev-tools qt6-l10n-tools
  libglm-dev libopenvdb-dev libboost-iostreams-dev libtbb-dev
  libosmesa6-dev libegl-dev libgl1-mesa-dri mesa-utils xvfb xauth
  libteem-dev libniftiio-dev libnifti2-dev libmuparser-dev libeigen3-dev libnanoflann-dev zlib1g-dev libbz2-dev
  libcgal-dev
  libgdcm-dev libtiff-dev libtinyxml2-dev
  clang libclang-rt-14-dev
  doxygen
)

install_missing() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    return
  fi
  echo "polyiso.sh: installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
}

build() {
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

# A private runtime dir silences Qt's XDG_RUNTIME_DIR warning under Xvfb.
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d /tmp/polyiso-xdg.XXXXXX)}
chmod 700 "$XDG_RUNTIME_DIR"

case "${1:-}" in
  run)
    install_missing
    build
    shift
    if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
      # The demo on its built-in default scene (or on the arguments given after "run").
      exec "$BUILD_DIR/demo/polyiso-demo" "$@"
    fi
    # No display (a server, CI): run the same demo under Xvfb and save what it shows.
    out=polyiso-demo.png
    echo "polyiso.sh: no display; running the demo under Xvfb and saving its default scene to $out"
    QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1600x1000x24" \
      "$BUILD_DIR/demo/polyiso-demo" "$@" --screenshot "$out" --size 1280x800
    echo "polyiso.sh: wrote $out"
    ;;
  test)
    install_missing
    build
    cd "$BUILD_DIR"
    # GL tests may skip only where POLYISO_ALLOW_NO_GL=1 marks a machine without GL; here a
    # missing GL context fails them unless you set it on purpose.
    if [ "${POLYISO_ALLOW_NO_GL:-}" = 1 ]; then
      echo "polyiso.sh: POLYISO_ALLOW_NO_GL=1: GL tests skip if there is no GL 4.5 context"
    fi
    # Widget tests need a display: run the suite under Xvfb with the xcb platform.
    QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1280x1024x24" \
      ctest --output-on-failure -j 2 --timeout 900
    # Say what was skipped (Qt Test's QSKIP passes in ctest): nothing, unless allowed above.
    skipped=$(grep -E '^SKIP   : ' Testing/Temporary/LastTest.log || true)
    if [ -n "$skipped" ]; then
      echo "polyiso.sh: skipped test functions:"
      echo "$skipped"
      if [ "${POLYISO_ALLOW_NO_GL:-}" != 1 ]; then
        echo "polyiso.sh: tests were skipped although POLYISO_ALLOW_NO_GL is not set" >&2
        exit 1
      fi
    else
      echo "polyiso.sh: every test function ran (none skipped)"
    fi
    ;;
  *)
    echo "usage: $0 run|test" >&2
    exit 2
    ;;
esac
