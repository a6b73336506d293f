#!/usr/bin/env bash
# Install what handtrack needs on Debian 12: idempotent, fast when everything is present.
# Usage: scripts/deps.sh [--no-java] [--no-python] [--no-viewer] [--with-gui] [--with-fuzz] [--with-browser]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
# HT_DEPS_NO_INSTALL=1 (set by ./ht test for the commands its tests run, inside a namespace that may
# have no network): only check; what is missing is an error at once instead of an install that hangs.
no_install() { # no_install WHAT
  if [ "${HT_DEPS_NO_INSTALL:-}" = 1 ]; then
    echo "deps.sh: error: $1 missing, and HT_DEPS_NO_INSTALL=1 forbids installing it (run scripts/deps.sh first)" >&2
    exit 1
  fi
}

pkgs=(liblcm-dev liblcm-bin libglib2.0-dev libserialport-dev libeigen3-dev libcmocka-dev
      cmake ninja-build pkg-config socat iproute2 util-linux gcc g++)
want_java=1; want_py=1; want_gui=0; want_fuzz=0; want_viewer=1; want_browser=0
for a in "$@"; do
  case "$a" in
    --no-java) want_java=0 ;;
    --no-python) want_py=0 ;;
    --with-gui) want_gui=1 ;;
    --with-fuzz) want_fuzz=1 ;;
    --no-viewer) want_viewer=0 ;;
    --with-browser) want_browser=1 ;;
    -h|--help) sed -n 2,3p "$0"; exit 0 ;;
    *) echo "deps.sh: error: unknown option '$a'" >&2; exit 2 ;;
  esac
done
[ "$want_java" = 1 ] && pkgs+=(liblcm-java libjchart2d-java default-jdk-headless)
[ "$want_gui" = 1 ] && pkgs+=(xvfb imagemagick x11-apps)
[ "$want_fuzz" = 1 ] && pkgs+=(clang libclang-rt-14-dev)
[ "$want_browser" = 1 ] && pkgs+=(chromium fonts-dejavu-core)
if [ "$want_viewer" = 1 ] && ! command -v npm >/dev/null 2>&1; then pkgs+=(npm); fi

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# a JDK may come from elsewhere (the machine's own); accept any working javac
if [ "$want_java" = 1 ] && command -v javac >/dev/null 2>&1; then
  tmp=(); for p in "${missing[@]}"; do [ "$p" = default-jdk-headless ] || tmp+=("$p"); done
  missing=("${tmp[@]+"${tmp[@]}"}")
fi

if [ "${#missing[@]}" -gt 0 ]; then
  no_install "Debian packages ${missing[*]}"
  if [ "$(id -u)" != 0 ]; then
    echo "deps.sh: error: missing Debian packages: ${missing[*]}" >&2
    echo "deps.sh: run as root:  sudo apt-get update && sudo apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 1
  fi
  echo "deps.sh: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [ "$want_py" = 1 ]; then
  venv="$here/.venv"
  stamp="$venv/.deps-stamp"
  req="$here/scripts/requirements.txt"
  if [ ! -x "$venv/bin/python" ]; then
    no_install "the Python venv (.venv)"
    echo "deps.sh: creating Python venv in .venv" >&2
    python3 -m venv "$venv" 2>/dev/null || {
      if [ "$(id -u)" = 0 ]; then apt-get install -y -qq python3-venv >/dev/null; python3 -m venv "$venv"
      else echo "deps.sh: error: python3 -m venv failed; install python3-venv" >&2; exit 1; fi; }
  fi
  if [ ! -f "$stamp" ] || [ "$req" -nt "$stamp" ]; then
    no_install "the Python tools of scripts/requirements.txt (or newer than .venv/.deps-stamp)"
    echo "deps.sh: installing Python tools (scripts/requirements.txt)" >&2
    "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$req"
    touch "$stamp"
  fi
fi
if [ "$want_viewer" = 1 ]; then
  vdir="$here/tools/viewer"
  if [ -L "$vdir/node_modules" ] && [ -d "$vdir/node_modules/three" ]; then
    : # a shared install (a symlink, e.g. a git worktree's): npm ci would empty its target and replace the link
  elif [ ! -f "$vdir/node_modules/.ht-stamp" ] || [ "$vdir/package-lock.json" -nt "$vdir/node_modules/.ht-stamp" ]; then
    no_install "the 3D view's npm packages (tools/viewer/node_modules/.ht-stamp)"
    echo "deps.sh: installing the 3D view's npm packages (tools/viewer)" >&2
    (cd "$vdir" && npm ci --no-audit --no-fund --loglevel=error >/dev/null) || {
      echo "deps.sh: error: npm ci in tools/viewer failed" >&2; exit 1; }
    touch "$vdir/node_modules/.ht-stamp"
  fi
fi
exit 0
