#!/bin/bash
# hrad solve's outputs onto devices, pipes and links (include/hrad/io/output_file.hpp): each is
# written through or followed, never replaced, and what the user gave is still what it was.
# Usage: output_targets.sh HRAD WORKDIR
set -u
hrad=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 2
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
is_kind() {  # is_kind TEST PATH WHAT: test -c, -p, -L ...
  test "$1" "$2" || fail "$2 is no longer $3"
}
solve() { timeout 120 "$hrad" solve cornell --quiet --eps 1e-4 "$@"; }
temporaries() { find /dev . -maxdepth 3 -name '*.tmp[0-9]*' 2>/dev/null | wc -l; }
before=$(temporaries)

# The devices are copies made here (the same device numbers: the same devices), so that a
# regression replaces these and not the machine's /dev/null. Without root, /dev cannot be
# written, and the real ones are safe to use.
null=/dev/null full=/dev/full
if [ "$(id -u)" = 0 ]; then
  mknod -m 666 null c 1 3 && mknod -m 666 full c 1 7 || { echo "mknod failed"; exit 2; }
  null=$PWD/null full=$PWD/full
fi
ln -s /proc/self/fd/1 stdout  # as /dev/stdout is

# /dev/null: written, still the device; also twice (it takes both).
solve --stats "$null" >out.txt 2>err.txt || fail "--stats /dev/null exited $?: $(cat err.txt)"
is_kind -c "$null" "a character device"
ln -s "$null" img.png
solve --stats "$null" --render img.png >out.txt 2>err.txt ||
  fail "--stats /dev/null --render img.png (-> /dev/null) exited $?: $(cat err.txt)"
is_kind -L img.png "a link"
is_kind -c "$null" "a character device"

# /dev/full: an error naming it, a non-zero exit, still the device.
if [ -c "$full" ]; then
  if solve --stats "$full" >out.txt 2>err.txt; then
    fail "--stats /dev/full exited 0"
  fi
  grep -q "full: cannot write to a character device: No space left on device" err.txt ||
    fail "--stats /dev/full: unexpected message: $(cat err.txt)"
  is_kind -c "$full" "a character device"
fi

# /dev/stdout (a link to /proc/self/fd/1) and /dev/fd/1 into a pipe: stdout is the JSON alone
# (the summary goes to stderr).
for out in stdout /dev/fd/1; do
  solve --stats $out 2>err.txt | python3 -c 'import json, sys; d = json.load(sys.stdin); assert d["method"] == "hierarchical", d' ||
    fail "--stats $out is not the statistics JSON alone: $(cat err.txt)"
  grep -q "input faces" err.txt || fail "--stats $out: the summary is not on stderr"
done
is_kind -L stdout "a link"

# A FIFO with a reader: the JSON arrives, the FIFO stays; a PNG through a link to a FIFO.
mkfifo stats.fifo
timeout 120 cat stats.fifo >got.json &  # a writer that never comes must not hang the test
solve --stats stats.fifo >/dev/null 2>err.txt || fail "--stats FIFO exited $?: $(cat err.txt)"
wait
python3 -c 'import json; json.load(open("got.json"))' || fail "the FIFO's reader got no JSON"
is_kind -p stats.fifo "a FIFO"
ln -s stats.fifo picture.png
timeout 120 cat stats.fifo >got.png &
solve --render picture.png --width 32 >/dev/null 2>err.txt || fail "--render via a FIFO: $(cat err.txt)"
wait
[ "$(head -c 8 got.png | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] ||
  fail "the FIFO's reader got no PNG"
is_kind -L picture.png "a link"

# A link to a file: the file is replaced, the link kept; a link to a directory is refused
# before the solve, and nothing changes.
mkdir real
echo old >real/stats.json
ln -s real/stats.json link.json
solve --stats link.json >/dev/null 2>err.txt || fail "--stats link exited $?: $(cat err.txt)"
is_kind -L link.json "a link"
python3 -c 'import json; json.load(open("real/stats.json"))' || fail "the link's target is not JSON"
ln -s real dir_link
if solve --stats dir_link >/dev/null 2>err.txt; then fail "--stats LINK-TO-DIRECTORY exited 0"; fi
grep -q "dir_link: cannot write the statistics: it is a link to a directory" err.txt ||
  fail "--stats LINK-TO-DIRECTORY: unexpected message: $(cat err.txt)"
is_kind -L dir_link "a link"
[ "$(ls real)" = "stats.json" ] || fail "real/ changed: $(ls real)"

# Lightmaps need a directory, and a device cannot take them: refused before the solve.
if solve --lightmaps "$null" >/dev/null 2>err.txt; then fail "--lightmaps /dev/null exited 0"; fi
grep -q "needs a directory, and this is a character device" err.txt ||
  fail "--lightmaps /dev/null: unexpected message: $(cat err.txt)"

[ "$(temporaries)" = "$before" ] || fail "temporary files were left behind"
[ $failures = 0 ] && echo "all output targets kept"
exit $((failures > 0))
