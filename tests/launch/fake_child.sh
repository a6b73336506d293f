#!/bin/sh
# A stand-in for one of ht-launch's children (copied under the name of each: ht-logger, ht-filter,
# ht-yost-driver, ht-yost-emulator, ht-viewer) for tests/launch/launch_test.py. It appends
# "<time> start|stop <name> <pid>" to $HT_FAKE_LOG (name: the program, "-SENSOR" with a driver's or emulator's --sensor),
# creates the --link path as the emulator does, and then does what $HT_FAKE_RULES says for it
# (space-separated NAME=ACTION): exit:N  exit N at every start; once:N  exit N at the first start
# only; runs:S1,S2,..:N  at the k-th start run Sk seconds, then exit N (after the list: as nothing);
# nothing: run until SIGTERM/SIGINT and log the stop.
# SIGTERM/SIGINT are caught from the first line: one that comes while this starts (the launcher stopping
# a session a moment after it started a child, on a loaded machine) is not lost or half-handled
got=0
sp=
trap 'got=1; [ -n "$sp" ] && kill "$sp" 2>/dev/null' TERM INT
me=$(basename "$0")
name=$me
prev=
for a in "$@"; do
    # the filter's --sensor lists the configured sensors; a driver's or emulator's names its one
    [ "$prev" = "--sensor" ] && [ "$me" != ht-filter ] && name="$me-$a"
    [ "$prev" = "--link" ] && : > "$a"
    prev=$a
done
now() { date +%s.%N; }
echo "$(now) start $name $$" >> "$HT_FAKE_LOG"
rule=
for r in $HT_FAKE_RULES; do
    case "$r" in "$name="*) rule=${r#*=} ;; esac
done
case "$rule" in
exit:*)
    echo "$me: error: a fake failure (exit ${rule#exit:})" >&2
    exit "${rule#exit:}" ;;
once:*)
    if [ ! -e "$HT_FAKE_LOG.$name.once" ]; then
        : > "$HT_FAKE_LOG.$name.once"
        echo "$me: error: a fake failure at the first start (exit ${rule#once:})" >&2
        exit "${rule#once:}"
    fi ;;
runs:*)
    k=$(cat "$HT_FAKE_LOG.$name.n" 2>/dev/null || echo 0)
    k=$((k + 1))
    echo "$k" > "$HT_FAKE_LOG.$name.n"
    list=${rule#runs:}
    code=${list##*:}
    s=$(echo "${list%:*}" | awk -F, -v k="$k" '{ print $k }')
    if [ -n "$s" ]; then
        sleep "$s" </dev/null >/dev/null 2>&1 &
        sp=$!
        [ "$got" = 1 ] && kill "$sp" 2>/dev/null
        wait "$sp"
        if [ "$got" = 1 ]; then # stopped while it ran
            echo "$(now) stop $name $$" >> "$HT_FAKE_LOG"
            exit 0
        fi
        echo "$me: error: a fake failure after $s s (exit $code)" >&2
        exit "$code"
    fi ;;
esac
# the sleep does not hold the launcher's stdout/stderr: were it left behind, a reader of those pipes
# (the test) would wait for it for 600 s (launch_usage_exit hung so once: the signal came between
# "sleep &" and "sp=$!", and the old trap killed nothing)
if [ "$got" = 0 ]; then
    sleep 600 </dev/null >/dev/null 2>&1 &
    sp=$!
    [ "$got" = 1 ] && kill "$sp" 2>/dev/null
    wait "$sp"
fi
echo "$(now) stop $name $$" >> "$HT_FAKE_LOG"
exit 0
