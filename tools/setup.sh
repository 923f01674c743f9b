#!/usr/bin/env bash
# One-command setup: creates .venv, installs the pinned dependencies and the project's
# packages (editable), and builds the aita_msgs interfaces into the venv with rosidl.
# Idempotent: each stage remembers a hash of its inputs and is skipped when they did not change.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${AITA_VENV:-$root/.venv}"
python="${AITA_PYTHON:-python3}"
stamps="$venv/.aita-stamps"
say() { printf '[setup] %s\n' "$*" >&2; }

hash_of() { { cat "$@" 2>/dev/null || true; } | sha256sum | cut -d" " -f1; }
fresh() { [ -f "$stamps/$1" ] && [ "$(cat "$stamps/$1")" = "$2" ]; }
stamp() { mkdir -p "$stamps"; printf '%s' "$2" > "$stamps/$1"; }

start=$(date +%s)

# 1. The virtual environment.
if [ ! -x "$venv/bin/python" ]; then
  say "creating $venv"
  "$python" -m venv "$venv"
fi
pip=("$venv/bin/python" -m pip --disable-pip-version-check -q)

# 2. Pinned third-party dependencies.
req_hash=$(hash_of "$root/tools/requirements.txt")
if ! fresh requirements "$req_hash"; then
  say "installing pinned dependencies (tools/requirements.txt)"
  "${pip[@]}" install -r "$root/tools/requirements.txt" 2> >(grep -v "is ignored: it is neither" >&2)
  stamp requirements "$req_hash"
fi

# 3. The interface package, built with plain CMake + rosidl into the venv's ROS prefix.
msgs="$root/aita_msgs"
msgs_hash=$(hash_of "$msgs/CMakeLists.txt" "$msgs/package.xml" "$msgs"/msg/*.msg "$msgs"/srv/*.srv)
if ! fresh aita_msgs "$msgs_hash" || [ ! -d "$venv/lib/python3.11/site-packages/aita_msgs" ]; then
  say "building aita_msgs (rosidl) into the venv"
  build="$root/ros2_ws/build/aita_msgs"
  rm -rf "$build"
  mkdir -p "$build"
  # AMENT_PREFIX_PATH must name the venv, or rosidl cannot find its typesupport packages.
  export AMENT_PREFIX_PATH="$venv"
  export PATH="$venv/bin:$PATH"
  cmake -S "$msgs" -B "$build" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$venv" -DCMAKE_INSTALL_PREFIX="$venv" \
    -DPython3_EXECUTABLE="$venv/bin/python" -DPython3_FIND_STRATEGY=LOCATION \
    -DBUILD_TESTING=OFF > "$build/configure.log" 2>&1 || { cat "$build/configure.log" >&2; exit 1; }
  cmake --build "$build" -j "$(nproc)" > "$build/build.log" 2>&1 || { tail -50 "$build/build.log" >&2; exit 1; }
  cmake --install "$build" > "$build/install.log" 2>&1 || { cat "$build/install.log" >&2; exit 1; }
  stamp aita_msgs "$msgs_hash"
fi

# 4. The project's Python packages, editable, so the code in the checkout is what runs.
pkgs=(aita_allocators aita_sim aita_nest tools)
pkg_hash=$(for p in "${pkgs[@]}"; do hash_of "$root/$p/setup.py" "$root/$p/setup.cfg" "$root/$p/package.xml"; done | sha256sum | cut -d' ' -f1)
if ! fresh packages "$pkg_hash" || [ ! -x "$venv/bin/aita" ]; then
  say "installing the project's packages (editable)"
  args=()
  for p in "${pkgs[@]}"; do args+=(-e "$root/$p"); done
  "${pip[@]}" install --no-deps --no-build-isolation --use-pep517 "${args[@]}" 2> >(grep -v "is ignored: it is neither" >&2)
  stamp packages "$pkg_hash"
fi

# 5. numba's on-disk caches of the compiled kernels. numba checks a cached kernel against its own
# source file only: a kernel whose callees in other modules changed would run stale machine code.
# When any of the compiled packages' sources changed, the caches go and are rebuilt on first use.
src_hash=$(find "$root/aita_allocators/aita_allocators" "$root/aita_sim/aita_sim" -name '*.py' -print0 | sort -z \
  | xargs -0 cat | sha256sum | cut -d' ' -f1)
if ! fresh kernels "$src_hash"; then
  if find "$root/aita_allocators" "$root/aita_sim" -path '*/__pycache__/*' \( -name '*.nbi' -o -name '*.nbc' \) \
      -print -quit | grep -q .; then
    say "sources changed: clearing numba's cached kernels"
    find "$root/aita_allocators" "$root/aita_sim" -path '*/__pycache__/*' \( -name '*.nbi' -o -name '*.nbc' \) -delete
  fi
  # Compiled once here, not by the first runs (a node set's first run of an allocator would
  # compile in each of its processes before its first step). Runs stay correct without it.
  say "compiling the kernels: every allocator a few steps in-process and as a node set"
  if ! "$venv/bin/python" -m aita_tools.warm_caches; then
    say "compiling ahead failed (the first runs compile instead)"
  fi
  stamp kernels "$src_hash"
fi

say "ready in $(( $(date +%s) - start )) s: $venv"
