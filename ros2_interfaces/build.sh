#!/usr/bin/env bash
# Generate, build and install the interface packages of this folder into a venv that holds the ros2 extra.
# usage: build.sh VENV BUILD_DIR      (JOBS=N: build parallelism, default 2; SKIP_PIP=1: the build
#        requirements are installed already)
# Skips the work when the venv already holds this folder's packages as they are now (a stamp in the venv).
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 VENV BUILD_DIR" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
venv=$(cd "$1" && pwd)
mkdir -p "$2"; build=$(cd "$2" && pwd)
py="$venv/bin/python"
packages="kobuki_ros_interfaces tf2_msgs"
stamp="$venv/.ros2_interfaces"
digest=$(cd "$here" && find . -type f ! -name '*.md' -print0 | sort -z | xargs -0 sha256sum | sha256sum | cut -c1-16)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$digest" ]; then exit 0; fi
command -v cmake >/dev/null || { echo "build.sh: needs cmake >= 3.20 and a C/C++ compiler (apt install cmake g++)" >&2; exit 1; }

if [ "${SKIP_PIP:-0}" != 1 ]; then
  if [ -x "$venv/bin/uv" ]; then "$venv/bin/uv" pip install -q --python "$py" -r "$here/build-requirements.txt"
  else "$py" -m pip install -q -r "$here/build-requirements.txt"; fi
fi

# rosidl finds the type supports to generate through the ament index of the prefix (the venv) at build time
export AMENT_PREFIX_PATH="$venv" CMAKE_PREFIX_PATH="$venv" PATH="$venv/bin:$PATH"
for package in $packages; do
  out="$build/$package"
  rm -rf "$out"; mkdir -p "$out"
  for step in configure build install; do
    case $step in
      configure) set -- cmake -S "$here/$package" -B "$out" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
                   -DCMAKE_PREFIX_PATH="$venv" -DCMAKE_INSTALL_PREFIX="$venv" -DPython3_EXECUTABLE="$py" ;;
      build) set -- cmake --build "$out" -j "${JOBS:-2}" ;;
      install) set -- cmake --install "$out" ;;
    esac
    "$@" >"$out/$step.log" 2>&1 || { echo "build.sh: $package: $step failed:" >&2; tail -30 "$out/$step.log" >&2; exit 1; }
  done
done
(cd / && "$py" -c 'from tf2_msgs.msg import TFMessage; from kobuki_ros_interfaces.msg import BumperEvent') \
  || { echo "build.sh: the built packages do not import" >&2; exit 1; }
echo "$digest" > "$stamp"
