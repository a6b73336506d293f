#!/usr/bin/env bash
# ./ht install-lab --config CONFIG [OPTIONS]: the lab box (docs/lab.md): a udev rule that names each
# Yost sensor /dev/yost/<serial> and gives the group access without root, and a systemd service that
# runs `ht-launch run CONFIG` with restart and journald logging.
#   --config FILE   the session config the service runs (checked with ht-launch check)
#   --user NAME     the service's user (default: $SUDO_USER, else the caller)
#   --group NAME    the group that gets the sensors; the user is added to it (default handtrack)
#   --workdir DIR   the service's working directory: relative log_dir in the config is under it
#                   (default: this checkout)
#   --prefix DIR    write the files under DIR (DIR/etc/udev/rules.d, DIR/etc/systemd/system) and print
#                   the commands that would activate them: no root needed, nothing activated
#   --dry-run       print the files and every command, change nothing
# Without --prefix or --dry-run it installs into /etc and activates (root: sudo ./ht install-lab ...).
set -euo pipefail
. "$(dirname "$0")/common.sh"
ht_check_args "$0" install-lab "--config --user --group --workdir --prefix --dry-run" -- "$@"
die() { echo "install-lab: error: $*" >&2; exit 2; }
config= user=${SUDO_USER:-$(id -un)} group=handtrack workdir=$root prefix= dry=0
while [ $# -gt 0 ]; do
  opt=$1 val=
  case "$opt" in
    --dry-run) dry=1; shift; continue ;;
    --*=*) val=${opt#*=}; opt=${opt%%=*}; shift ;;
    --*) [ $# -ge 2 ] && [ "${2#-}" = "$2" ] || die "$opt needs a value"; val=$2; shift 2 ;;
    *) die "unexpected argument '$opt' (try ./ht install-lab --help)" ;;
  esac
  case "$opt" in
    --config) config=$val ;; --user) user=$val ;; --group) group=$val ;;
    --workdir) workdir=$val ;; --prefix) prefix=$val ;;
  esac
done
name_ok() { [[ $1 =~ ^[a-z_][a-z0-9_-]{0,31}$ ]]; }
[ -n "$config" ] || die "--config FILE is required (the session the service runs)"
[ -f "$config" ] || die "--config: '$config' is not a file"
config=$(cd "$(dirname "$config")" && pwd)/$(basename "$config")
name_ok "$user" || die "--user: '$user' is not a user name"
name_ok "$group" || die "--group: '$group' is not a group name"
[ -d "$workdir" ] || die "--workdir: '$workdir' is not a directory"
workdir=$(cd "$workdir" && pwd)
for p in "$config" "$workdir" "$root"; do # systemd splits ExecStart= on white space
  case "$p" in *[[:space:]\"\'\\%\$]*) die "'$p': a path with spaces, quotes, % or \$ cannot go into the unit" ;; esac
done
launch="$root/build/release/bin/ht-launch"
if [ -x "$launch" ]; then
  out=$("$launch" check "$config" 2>&1) || { echo "$out" >&2; die "--config: '$config' is not a valid session (ht-launch check above)"; }
elif [ $dry = 0 ] && [ -z "$prefix" ]; then
  ht_build release > /dev/null
fi

# the two files, rendered
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed "s/GROUP=\"handtrack\"/GROUP=\"$group\"/; s/group \"handtrack\"/group \"$group\"/" \
  "$root/tools/lab/99-handtrack-yost.rules" > "$tmp/99-handtrack-yost.rules"
sed -e "s|@CONFIG@|$config|g" -e "s|@ROOT@|$root|g" -e "s|@USER@|$user|g" -e "s|@GROUP@|$group|g" \
    -e "s|@WORKDIR@|$workdir|g" -e "s|@HT_LAUNCH@|$launch|g" "$root/tools/lab/handtrack.service.in" > "$tmp/handtrack.service"
! grep -q '@[A-Z_]*@' "$tmp/handtrack.service" || die "internal: a placeholder left in the unit"

rules_dir=${prefix}/etc/udev/rules.d unit_dir=${prefix}/etc/systemd/system
activate=(
  "getent group $group >/dev/null || groupadd --system $group"
  "usermod -a -G $group $user"
  "udevadm control --reload-rules"
  "udevadm trigger --action=change --subsystem-match=tty --attr-match=idVendor=2476"
  "systemctl daemon-reload"
  "systemctl enable --now handtrack.service"
)
if [ $dry = 1 ]; then
  for f in 99-handtrack-yost.rules:$rules_dir handtrack.service:$unit_dir; do
    echo "# would write ${f#*:}/${f%%:*}:"
    sed 's/^/    /' "$tmp/${f%%:*}"
  done
  echo "# would run (as root):"
  printf '    %s\n' "${activate[@]}"
  exit 0
fi
if [ -z "$prefix" ] && [ "$(id -u)" != 0 ]; then
  echo "install-lab: error: installing into /etc needs root: sudo ./ht install-lab ... (or --dry-run, or --prefix DIR)" >&2
  exit 1
fi
mkdir -p "$rules_dir" "$unit_dir"
install -m 644 "$tmp/99-handtrack-yost.rules" "$rules_dir/99-handtrack-yost.rules"
install -m 644 "$tmp/handtrack.service" "$unit_dir/handtrack.service"
echo "install-lab: wrote $rules_dir/99-handtrack-yost.rules and $unit_dir/handtrack.service"
if [ -n "$prefix" ]; then
  echo "install-lab: not activated (--prefix); as root, after copying the files to /etc:"
  printf '    %s\n' "${activate[@]}"
  exit 0
fi
for c in "${activate[@]}"; do
  echo "install-lab: $c"
  bash -c "$c"
done
echo "install-lab: done. Sensors: ls -l /dev/yost/; the session: systemctl status handtrack; its log: journalctl -u handtrack -f"
echo "install-lab: $user gets the group '$group' at the next login"
