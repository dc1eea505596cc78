#!/usr/bin/env bash
# Create or update the project's virtual environment in .venv/ (git-ignored):
#   1. a CPython 3.12 venv,
#   2. the pinned dependencies: pip install -r requirements.txt -c constraints.txt,
#   3. the auv_dock_msgs interface package, built with plain cmake (no colcon) into the venv prefix,
#   4. editable installs of auv_dock_guidance and auv_dock_sim.
# build/COLCON_IGNORE keeps colcon out of build/ (README "Building with colcon").
# Each step is skipped when the hash of its inputs matches the one recorded in .venv/.bootstrap-stamp,
# so an up-to-date run takes well under a second. Progress goes to stderr.
#
# Usage: scripts/bootstrap.sh [--force]
# Environment: AUV_DOCK_PYTHON=/path/to/python3.12 overrides the interpreter search.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
VPY="$VENV/bin/python"
BUILD="$ROOT/build/auv_dock_msgs"
STAMP="$VENV/.bootstrap-stamp"
PY_PKGS=(auv_dock_guidance auv_dock_sim)

log() { printf 'bootstrap: %s\n' "$*" >&2; }
die() { printf 'bootstrap: error: %s\n' "$*" >&2; exit 1; }

force=0
case "${1:-}" in
  --force) force=1 ;;
  "") ;;
  *) die "unknown argument '$1' (usage: scripts/bootstrap.sh [--force])" ;;
esac

# The venv's python re-execs itself once with LD_LIBRARY_PATH set (ros-wheels-bootstrapper .pth),
# guarded by this variable. Inherited from another venv's python it would suppress that re-exec.
unset _ROS_WHEELS_BOOTSTRAP_COMPLETE

cd "$ROOT"

# build/ holds this script's cmake tree of auv_dock_msgs, with a generated setup.py: a colcon
# workspace that contains this repository (src/auv-dock) must not take it for a package.
mkdir -p "$ROOT/build"
[[ -e "$ROOT/build/COLCON_IGNORE" ]] || : >"$ROOT/build/COLCON_IGNORE"

is_py312() { [[ -x "$1" ]] && "$1" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 12))' >/dev/null 2>&1; }

find_python() {
  local cand
  local -a cands=()
  if [[ -n "${AUV_DOCK_PYTHON:-}" ]]; then
    is_py312 "$AUV_DOCK_PYTHON" || die "AUV_DOCK_PYTHON=$AUV_DOCK_PYTHON is not a working Python 3.12"
    echo "$AUV_DOCK_PYTHON"; return
  fi
  local pyenv_root=""
  if command -v pyenv >/dev/null 2>&1; then pyenv_root="$(pyenv root 2>/dev/null || true)"; fi
  pyenv_root="${pyenv_root:-${PYENV_ROOT:-$HOME/.pyenv}}"
  # Newest 3.12.x first.
  while IFS= read -r cand; do cands+=("$cand"); done < <(
    compgen -G "$pyenv_root/versions/3.12.*/bin/python3" | sort -V -r || true)
  # On PATH; pyenv's shim exists but refuses while the global version is not 3.12, so run it.
  for cand in python3.12 python3; do
    if command -v "$cand" >/dev/null 2>&1; then cands+=("$(command -v "$cand")"); fi
  done
  for cand in "${cands[@]}"; do
    if is_py312 "$cand"; then echo "$cand"; return; fi
  done
  die "Python 3.12 is required (ROS 2 Jazzy wheels are cp312): install it, e.g. 'pyenv install 3.12', or set AUV_DOCK_PYTHON=/path/to/python3.12"
}

# hash_inputs EXTRA FILE...: hash of the files (paths relative to ROOT) and a string (a chained step hash).
hash_inputs() {
  local extra="$1"; shift
  { sha256sum -- "$@"; echo "$extra"; } | sha256sum | cut -d' ' -f1
}
stamp_get() { [[ -f "$STAMP" ]] && sed -n "s/^$1=//p" "$STAMP" || true; }
stamp_set() {
  local tmp="$STAMP.tmp"
  { [[ -f "$STAMP" ]] && grep -v "^$1=" "$STAMP" || true; echo "$1=$2"; } >"$tmp"
  mv "$tmp" "$STAMP"
}
up_to_date() { [[ $force -eq 0 && "$(stamp_get "$1")" == "$2" ]]; }

# ---------------------------------------------------------------- 1. venv
if ! is_py312 "$VPY"; then
  py="$(find_python)"
  log "creating .venv with $py"
  rm -rf "$VENV"
  "$py" -m venv "$VENV"
fi

# ---------------------------------------------------------------- 2. pinned dependencies
deps_hash="$(hash_inputs "" requirements.txt constraints.txt scripts/bootstrap.sh)"
if up_to_date deps "$deps_hash"; then
  log "dependencies up to date"
else
  log "installing pinned dependencies (requirements.txt, constraints.txt)"
  "$VPY" -m pip install --quiet -c constraints.txt pip
  "$VPY" -m pip install --quiet -r requirements.txt -c constraints.txt
  rm -rf "$BUILD"   # reinstalled wheels: configure the message package from scratch
  stamp_set deps "$deps_hash"
fi

# ---------------------------------------------------------------- 3. auv_dock_msgs
# The rosidl wheels' exported cmake files carry the wheel builder's include dirs
# (/opt/python/cp312-cp312/include/python3.12 and numpy's include dir under it); CMake refuses
# nonexistent INTERFACE_INCLUDE_DIRECTORIES, so point them at this venv's own. Idempotent.
fix_wheel_include_dirs() {
  "$VPY" - "$VENV" <<'PYEOF'
import pathlib, re, sys, sysconfig
import numpy
venv = pathlib.Path(sys.argv[1])
py_inc = sysconfig.get_paths()['include']
np_inc = numpy.get_include()
py_re = re.compile(r'[^;"\s]*/include/python3\.\d+(?=[;"])')
np_re = re.compile(r'[^;"\s]*/numpy/(?:_core|core)/include(?=[;"])')
changed = 0
for path in sorted(venv.glob('share/*/cmake/*.cmake')):
    text = path.read_text()
    if 'INTERFACE_INCLUDE_DIRECTORIES' not in text:
        continue
    new = np_re.sub(lambda m: np_inc, py_re.sub(lambda m: py_inc, text))
    if new != text:
        path.write_text(new)
        changed += 1
print(f'bootstrap: rewrote include dirs in {changed} cmake file(s)' if changed else
      'bootstrap: wheel cmake include dirs already point at this venv', file=sys.stderr)
PYEOF
}

mapfile -t msg_files < <(find auv_dock_msgs -type f -not -name '*~' | LC_ALL=C sort)
msgs_hash="$(hash_inputs "$deps_hash" "${msg_files[@]}")"
site_pkgs="$("$VPY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
if up_to_date msgs "$msgs_hash" && [[ -d "$site_pkgs/auv_dock_msgs" ]]; then
  log "auv_dock_msgs up to date"
else
  fix_wheel_include_dirs
  log "building auv_dock_msgs (cmake, log: build/auv_dock_msgs/bootstrap.log)"
  mkdir -p "$BUILD"
  msg_log="$BUILD/bootstrap.log"
  start=$SECONDS
  if ! (
    export PATH="$VENV/bin:$PATH" AMENT_PREFIX_PATH="$VENV" CMAKE_PREFIX_PATH="$VENV"
    cmake -S auv_dock_msgs -B "$BUILD" \
      -DCMAKE_INSTALL_PREFIX="$VENV" \
      -DPython3_EXECUTABLE="$VPY" \
      -DCMAKE_BUILD_TYPE=Release \
      -DBUILD_TESTING=OFF
    cmake --build "$BUILD" --parallel "$(nproc 2>/dev/null || echo 2)"
    cmake --install "$BUILD"
  ) >"$msg_log" 2>&1; then
    tail -n 40 "$msg_log" >&2
    die "building auv_dock_msgs failed (full log: $msg_log)"
  fi
  # Generated python package -> $VENV/lib/python3.12/site-packages/auv_dock_msgs, C/C++ typesupport
  # libraries -> $VENV/lib, which the ros-wheels-bootstrapper puts on LD_LIBRARY_PATH.
  "$VPY" -c 'from auv_dock_msgs.msg import UsblFix; UsblFix()' \
    || die "auv_dock_msgs was installed but does not import"
  log "auv_dock_msgs built and installed in $((SECONDS - start)) s"
  stamp_set msgs "$msgs_hash"
fi

# ---------------------------------------------------------------- 4. editable python packages
pkg_files=()
for p in "${PY_PKGS[@]}"; do pkg_files+=("$p/setup.py" "$p/setup.cfg" "$p/package.xml"); done
pkgs_hash="$(hash_inputs "$deps_hash" "${pkg_files[@]}")"
if up_to_date pkgs "$pkgs_hash"; then
  log "python packages up to date"
else
  log "installing ${PY_PKGS[*]} (editable)"
  editable=()
  for p in "${PY_PKGS[@]}"; do editable+=(-e "./$p"); done
  # compat mode = a static .pth with the package roots. The default (lenient) mode installs an import
  # hook that a directory named like the package in the current directory shadows (the package roots
  # auv_dock_sim/ and auv_dock_guidance/ sit in the repo root, where 'python -m pytest' runs).
  # setuptools is pinned in constraints.txt, so the transitional compat mode stays available.
  mkdir -p "$ROOT/build"
  pkg_log="$ROOT/build/editable-install.log"
  if ! "$VPY" -m pip install --no-deps --no-build-isolation \
      --config-settings editable_mode=compat "${editable[@]}" >"$pkg_log" 2>&1; then
    tail -n 40 "$pkg_log" >&2
    die "editable install failed (full log: $pkg_log)"
  fi
  stamp_set pkgs "$pkgs_hash"
fi
log "ready: $VENV"
