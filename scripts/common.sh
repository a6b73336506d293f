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

ht_help() { # ht_help SCRIPT: print SCRIPT's header comment (its usage)
  sed -n '2,/^set /{/^#/p}' "$1" | sed 's/^# \{0,1\}//'
}

ht_check_args() { # ht_check_args SCRIPT NAME ALLOWED_OPTIONS -- ARGS...: before any install or build,
  # -h/--help prints the usage and exits 0; an option not in ALLOWED_OPTIONS (space-separated)
  # exits 2 with a message. Arguments after a lone -- are not looked at.
  local script=$1 name=$2 allowed=" $3 " a; shift 3; [ "${1:-}" = -- ] && shift
  for a in "$@"; do
    case "$a" in
      -h|--help) ht_help "$script"; exit 0 ;;
      --) return 0 ;;
      -*) case "$allowed" in *" ${a%%=*} "*) ;; *)
            echo "$name: error: unknown option '$a' (usage: ./ht $name --help)" >&2; exit 2 ;; esac ;;
    esac
  done
}
