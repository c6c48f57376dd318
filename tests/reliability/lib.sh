# Helpers the reliability cases source: . "$SOURCE/tests/reliability/lib.sh"
# (bash, under the runner's -euo pipefail).

# A group scene that runs for several seconds of wall time on one thread, writing a
# .part that grows at every flush: the target of kills, locks and full disks.
slow_scene() {
  cp "$SOURCE/configs/table1_group.yaml" slow.yaml
  echo "--set particles.count=300 --set run.t_end=120 --set run.min_blocks=400 --threads 1"
}

# A run that finishes in well under a second.
quick_args() {
  echo "--set run.t_end=4 --set run.spin_up=1 --set run.block=1 --set run.min_blocks=100"
}

# Root attribute NAME of the run file FILE, printed (empty when absent); fails when h5py
# cannot open the file.
h5_attr() {
  /usr/bin/python3 -c '
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    v = f.attrs.get(sys.argv[2])
    print("" if v is None else (v.decode() if isinstance(v, bytes) else v))' "$1" "$2"
}

# Whether FILE is a readable run file: h5py opens it and lists every object in it.
readable() {
  /usr/bin/python3 -c '
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    f.visititems(lambda name, obj: None)
    dict(f.attrs)' "$1" 2>/dev/null
}

# The LD_PRELOAD list that loads LIB into $BEDLOAD: a sanitized binary's runtime (libasan)
# must come first in the preload order, so it goes before LIB when $BEDLOAD links one.
preload() {
  local runtime
  runtime="$(ldd "$BEDLOAD" | awk '$1 ~ /^libasan\.so/ {print $3}')"
  echo "${runtime:+$runtime }$1"
}

# Fails the case with a message.
fail() {
  echo "FAIL: $*"
  exit 1
}

# Checks that the file ERR holds exactly one line.
one_line() {
  [ "$(wc -l <"$1")" -eq 1 ] || { cat "$1"; fail "expected a one-line error, got the above"; }
}

# Those of the processes PIDS... still running (a zombie has ended), one a line.
still_running() {
  local p state
  for p in "$@"; do
    state="$(awk '{print $3}' "/proc/$p/stat" 2>/dev/null || true)"
    if [ -n "$state" ] && [ "$state" != Z ]; then echo "$p"; fi
  done
}

# Waits up to 10 s for the processes PIDS... to end; prints those still running then.
wait_ended() {
  local _
  for _ in $(seq 100); do
    [ -z "$(still_running "$@")" ] && break
    sleep 0.1
  done
  still_running "$@"
}
