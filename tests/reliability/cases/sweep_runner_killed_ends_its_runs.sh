# tier: slow
# A sweep's runner killed outright (SIGKILL: it has no chance to stop its runs): the runs it
# started end within seconds too, each keeping a readable .part, and none is left holding
# its output's lock, so that the sweep started again at once runs every point.
. "$SOURCE/tests/reliability/lib.sh"
sweep_file() {  # sweep_file T_END MIN_BLOCKS
  cat <<YAML
sweep: k
scene: $SOURCE/configs/table1_group.yaml
set: [flow.tau_star=~, particles.count=16, output.trajectories=false, run.t_end=$1,
      run.spin_up=1, run.block=4, run.min_blocks=$2, run.prerun_t_end=5]
axes: [{key: flow.u_star, values: [0.1, 0.12]}]
single: false
YAML
}
sweep_file 40000 10000 > long.yaml  # runs of minutes
sweep_file 8 2 > short.yaml
"$BEDLOAD" sweep long.yaml -o out --jobs 2 > log.txt 2>&1 &
runner=$!
runs=""
for _ in $(seq 300); do  # both runs started, each with its .part
  runs="$(pgrep -P "$runner" || true)"
  [ "$(echo $runs | wc -w)" -eq 2 ] && [ "$(ls out/runs/*.part 2>/dev/null | wc -l)" -eq 2 ] && break
  sleep 0.2
done
[ "$(echo $runs | wc -w)" -eq 2 ] || { echo "the sweep never had two runs going"; kill "$runner"; exit 1; }
kill -9 "$runner"
wait "$runner" || true
left="$(wait_ended $runs)"
if [ -n "$left" ]; then
  echo "runs $(echo $left) outlived their killed runner by 10 s"
  kill $left
  exit 1
fi
for p in out/runs/*.part; do
  "$BEDLOAD" inspect "$p" > inspect.txt || { echo "$p is unreadable"; exit 1; }
  grep -q '"status": "interrupted"' inspect.txt || { echo "$p is not marked interrupted"; cat inspect.txt; exit 1; }
done
"$BEDLOAD" sweep short.yaml -o out --jobs 2
[ -e out/sweep.h5 ]
