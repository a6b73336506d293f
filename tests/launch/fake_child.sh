#!/bin/sh
# A stand-in for one of ht-launch's children (copied under the name of each: ht-logger, ht-filter,
# ht-yost-driver, ht-yost-emulator, ht-viewer) for tests/launch/launch_test.py. It appends
# "<time> start|stop <name> <pid>" to $HT_FAKE_LOG (name: the program, "-SENSOR" with a driver's or emulator's --sensor),
# creates the --link path as the emulator does, and then does what $HT_FAKE_RULES says for it
# (space-separated NAME=ACTION): exit:N  exit N at every start; once:N  exit N at the first start
# only; runs:S1,S2,..:N  at the k-th start run Sk seconds, then exit N (after the list: as nothing);
# nothing: run until SIGTERM/SIGINT and log the stop.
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
        sleep "$s"
        echo "$me: error: a fake failure after $s s (exit $code)" >&2
        exit "$code"
    fi ;;
esac
trap 'kill $sp 2>/dev/null; echo "$(now) stop $name $$" >> "$HT_FAKE_LOG"; exit 0' TERM INT
sleep 600 &
sp=$!
wait $sp
