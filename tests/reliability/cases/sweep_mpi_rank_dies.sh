# tier: slow
# A worker rank killed part-way through an `mpirun -n 2` sweep: the sweep ends within
# seconds with a non-zero status (no rank waits for it forever), the runs the killed rank
# started end with it (none is left holding its output's lock), no sweep.h5 claims to be
# complete, and the sweep started again at once (its runs made short) finishes.
. "$SOURCE/tests/reliability/lib.sh"
sweep_file() {  # sweep_file T_END MIN_BLOCKS
  cat <<YAML
sweep: k
scene: $SOURCE/configs/table1_group.yaml
set: [flow.tau_star=~, particles.count=16, output.trajectories=false, run.t_end=$1,
      run.spin_up=1, run.block=4, run.min_blocks=$2, run.prerun_t_end=5]
axes: [{key: flow.u_star, values: [0.1, 0.12]}]
replicas: 2
single: false
YAML
}
sweep_file 40000 10000 > k.yaml  # runs of minutes: none ends of itself during the case
sweep_file 8 2 > short.yaml      # the same runs, short, for the sweep started again
mpi=(mpirun -n 2 --oversubscribe --allow-run-as-root "$BEDLOAD" sweep)
"${mpi[@]}" k.yaml -o out > log.txt 2>&1 &
launcher=$!
rank1=""
for _ in $(seq 100); do  # the rank-1 process, once it runs a child
  for p in $(pgrep -f "sweep k.yaml -o out" || true); do
    if tr '\0' '\n' < "/proc/$p/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1' &&
       pgrep -P "$p" > /dev/null; then rank1="$p"; fi
  done
  [ -n "$rank1" ] && break
  sleep 0.2
done
[ -n "$rank1" ] || { echo "rank 1 never started a run"; kill "$launcher"; exit 1; }
runs="$(pgrep -P "$rank1")"
kill -9 "$rank1"
status=0
for _ in $(seq 150); do kill -0 "$launcher" 2>/dev/null || break; sleep 0.2; done
if kill -0 "$launcher" 2>/dev/null; then
  echo "the sweep still runs 30 s after rank 1 died"; kill "$launcher"; exit 1
fi
wait "$launcher" || status=$?
[ "$status" -ne 0 ] || { echo "the sweep exited 0 after a rank died"; cat log.txt; exit 1; }
grep -q 'rank 1' log.txt || { echo "the failure does not name the rank:"; cat log.txt; exit 1; }
left="$(wait_ended $runs)"
[ -z "$left" ] || { echo "runs $(echo $left) outlived their killed rank by 10 s"; kill $left; exit 1; }
[ ! -e out/sweep.h5 ] || { echo "sweep.h5 written although a rank died"; exit 1; }
"${mpi[@]}" short.yaml -o out > resume.txt 2>&1 || { cat resume.txt; exit 1; }
grep -q '"ranks": 2' out/timing.json
[ -e out/sweep.h5 ]
