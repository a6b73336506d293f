# Sourced by the scripts: paths and the build step.
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export HT_ROOT=$root
venv="$root/.venv"

ht_build() { # ht_build PRESET: configure if needed, build (ninja rebuilds only what is stale)
  local preset=$1 dir="$root/build/$1"
  if [ ! -f "$dir/build.ninja" ]; then
    cmake --preset "$preset" -S "$root" >/dev/null
  fi
  cmake --build "$dir" -j "$(nproc)"
}

ht_env() { # the environment for tools: python types, venv
  local dir="$root/build/${1:-release}"
  export PATH="$dir/bin:$venv/bin:$PATH"
  export PYTHONPATH="$dir/lcmtypes/gen/python:$root/tools${PYTHONPATH:+:$PYTHONPATH}"
  export HT_BUILD_DIR="$dir"
}
