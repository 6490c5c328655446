#!/usr/bin/env bash
# A hostile trial of every input surface of ns-tui: options, environment
# variables, files, key scripts, the explorer's prompt and signals. Each case
# states what must happen (an exit status, one short clean line, a file
# kept); the script prints one line per failure and the counts at the end,
# and exits 1 if any case failed.
#
#   tests/hostile/trial.sh [path/to/ns-tui]     (default: target/debug/ns-tui)
set -u
BIN=$(realpath "${1:-target/debug/ns-tui}")
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cd "$WORK" || exit 1
unset NS_TUI_MAX_MEMORY NS_TUI_NAMED_TEMP NO_COLOR
pass=0 fail=0

ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); printf 'FAIL %s\n' "$1"; }

# The last run's stderr is one line under 4 KB with no raw control (but
# its newline) and no bidirectional character.
clean_line() {
    [ "$(wc -l < err)" -eq 1 ] && [ "$(wc -c < err)" -lt 4096 ] &&
        ! LC_ALL=C grep -q $'[\x01-\x08\x0b-\x1f\x7f]' err &&
        ! grep -qP '[\x{80}-\x{9f}\x{202a}-\x{202e}\x{2066}-\x{2069}\x{200e}\x{200f}\x{061c}]' err
}

# refuse NAME ARGS...: exit 2 with one clean line.
refuse() {
    local name=$1; shift
    local rc=0
    timeout 20 "$BIN" "$@" > out 2> err < /dev/null || rc=$?
    if [ "$rc" -eq 2 ] && clean_line; then ok; else bad "$name (exit $rc, $(wc -c < err) bytes)"; fi
}

# fails NAME ARGS...: an error that is not the user's (exit 1), one clean line.
fails() {
    local name=$1; shift
    local rc=0
    timeout 20 "$BIN" "$@" > out 2> err < /dev/null || rc=$?
    if [ "$rc" -eq 1 ] && clean_line; then ok; else bad "$name (exit $rc, $(wc -c < err) bytes)"; fi
}

# accept NAME ARGS...: exit 0.
accept() {
    local name=$1; shift
    local rc=0
    timeout 60 "$BIN" "$@" > out 2> err < /dev/null || rc=$?
    if [ "$rc" -eq 0 ]; then ok; else bad "$name (exit $rc: $(head -c 200 err))"; fi
}

long=$(head -c 100000 /dev/zero | tr '\0' 9)
rlo=$(printf '0.3\342\200\2561')           # U+202E
lri=$(printf '\342\201\2467\342\201\251')  # U+2066 … U+2069
esc=$(printf '\033[2J\033[31mred')
nel=$(printf '1\302\2052')                 # U+0085
nl=$(printf '1\n2')
values=("$long" "$rlo" "$lri" "$esc" "$nel" "$nl" "" " " "-1" "inf" "NaN" "1e999" "🚗" "０.３")

# Options: every hostile value on every option, as two arguments and as one.
options=("headway --seed" "headway --shard" "headway --model" "headway --p" "headway --density"
    "headway --vmax" "headway --detector" "headway --defect" "headway --length" "headway --steps"
    "theory --tmax" "theory --p" "theory --bin" "gaps --replicas" "gaps --gmax" "sweep --densities"
    "calibrate --budget" "calibrate --data" "--p" "--fps" "--theme" "--export-dir")
for o in "${options[@]}"; do
    read -r cmd flag <<< "$o"
    [ "$cmd" = "${cmd#-}" ] || { flag=$cmd; cmd=; }
    for v in "${values[@]}"; do
        if [ -n "$cmd" ]; then
            refuse "$cmd $flag ${v:0:20}" $cmd "$flag" "$v"
            refuse "$cmd $flag=${v:0:20}" $cmd "$flag=$v"
        else
            refuse "$flag ${v:0:20} (explorer)" "$flag" "$v"
        fi
    done
done
for v in "$long" "$rlo" "$esc" "$nl"; do
    refuse "unknown option ${v:0:20}" "--$v"
    refuse "unknown subcommand ${v:0:20}" "$v"
    refuse "headway unknown ${v:0:20}" headway "--$v=1"
done

# Environment variables.
for v in abc 1e999 '8 G' -1 "$long" "$rlo" "$esc"; do
    NS_TUI_MAX_MEMORY=$v refuse "NS_TUI_MAX_MEMORY ${v:0:20}" theory --tmax 5
done
NS_TUI_MAX_MEMORY=64M refuse "a memory cap too small" headway --length 100000000 --detector all
for v in 1000 0 abc; do
    RAYON_NUM_THREADS=$v accept "RAYON_NUM_THREADS=$v" headway --length 200 --steps 200 --replicas 2
done
rc=0; TERM=dumb timeout 10 "$BIN" > out 2> err < /dev/null || rc=$?
if [ "$rc" -ne 0 ] && clean_line && ! grep -q $'\033' out; then ok; else bad "TERM=dumb ($rc)"; fi
COLUMNS=$long accept "COLUMNS huge" theory --tmax 5

# Files given to --data.
printf 'h\n1\n2\n3\n' > h.csv
seq 1 200000 | sed 's/^/c/' | paste -sd, > wide.csv
printf '1\n2\n"3\n' > quote.txt
printf 'h\n1\n"2\n' > quote.csv
printf '1\n\342\200\2562\n' > bidi.txt
printf '1\n\033[31m2\n' > escape.txt
head -c 3000 /dev/zero | tr '\0' 7 > longline.txt
printf '1e308\n1e308\n3\n' > huge.txt
for f in wide.csv quote.txt bidi.txt escape.txt longline.txt /dev/zero /nonexistent .; do
    refuse "--data $f" headway --data "$f"
done
refuse "--data-column against 200000 columns" headway --data wide.csv --data-column "h$rlo"
refuse "--data-column $long" headway --data h.csv --data-column "${long:0:5000}"
refuse "an unclosed quote on the last line" headway --data quote.csv --data-column h
ln -s loopb loopa; ln -s loopa loopb
refuse "--export-dir a symlink loop" --export-dir loopa
fails "-o into a symlink loop" theory --tmax 5 -o loopa/x.csv
fails "-o in a missing directory" theory --tmax 5 -o nodir/x.csv

# Key scripts.
printf 'q\n' > k.ok
printf 'nosuchkey\n' > k.bad
printf '%s\n' "$long" > k.long
printf 'sleep 99999999999h\n' > k.sleep
printf '\342\200\256\nq\n' > k.bidi
accept "record --keys (q)" record --keys k.ok --out ok.cast --length 100
for k in k.bad k.long k.sleep /dev/zero /nonexistent; do
    refuse "record --keys $k" record --keys "$k" --out x.cast --length 100
done
accept "record --keys /dev/null (ends at once)" record --keys /dev/null --out null.cast --length 100

# The prompt, through a key script: a hostile value typed is never drawn raw.
for v in "$rlo" "$lri"; do
    { printf ':\np\nspace\n'; printf '%s' "$v" | grep -o . ; printf 'Enter\nsleep 500ms\nq\n'; } > k.prompt
    rc=0; timeout 60 "$BIN" record --keys k.prompt --out p.cast --length 100 > out 2> err || rc=$?
    if [ "$rc" -eq 0 ] && ! grep -qP '[\x{202a}-\x{202e}\x{2066}-\x{2069}]' p.cast &&
        grep -q "invalid value" p.cast; then ok; else bad "prompt :p ${v:0:10} ($rc)"; fi
done

# Signals: an output cut by a signal leaves no file and no temporary one.
# (A background job of a script starts with SIGINT ignored, and an ignored
# signal stays ignored: INT must leave it running, then TERM ends it.)
"$BIN" headway --length 100000 --steps 100000000 -o int.json 2> err &
pid=$!; sleep 1; kill -s INT "$pid"; sleep 1
if kill -0 "$pid" 2> /dev/null; then ok; else bad "SIGINT ignored at start stays ignored"; fi
kill -s TERM "$pid"; wait "$pid"
for sig in TERM HUP; do
    "$BIN" headway --length 100000 --steps 100000000 -o sig.json 2> err &
    pid=$!; sleep 1; kill -s "$sig" "$pid"; wait "$pid"; rc=$?
    if [ "$rc" -ne 0 ] && [ -z "$(ls -A | grep -E '^(sig\.json|\.sig|\.tmp)')" ]; then ok; else bad "SIG$sig ($rc)"; fi
done
nohup "$BIN" headway --length 2000 --steps 20000 -o nohup.json > /dev/null 2> err &
pid=$!; sleep 0.5; kill -s HUP "$pid"; wait "$pid"; rc=$?
if [ "$rc" -eq 0 ] && [ -s nohup.json ]; then ok; else bad "nohup keeps running on SIGHUP ($rc)"; fi
"$BIN" theory --tmax 5 | head -c 10 > /dev/null; rc=${PIPESTATUS[0]}
if [ "$rc" -eq 0 ]; then ok; else bad "a closed pipe ($rc)"; fi
rc=0; "$BIN" theory --tmax 5 >&- 2> err || rc=$?
if [ "$rc" -eq 1 ] && clean_line; then ok; else bad "a closed stdout ($rc)"; fi
rc=0; "$BIN" theory --tmax 5 > /dev/full 2> err || rc=$?
if [ "$rc" -eq 1 ] && clean_line; then ok; else bad "a full disk ($rc)"; fi

printf 'hostile trial: %d passed, %d failed, %d cases\n' "$pass" "$fail" $((pass + fail))
[ "$fail" -eq 0 ]
