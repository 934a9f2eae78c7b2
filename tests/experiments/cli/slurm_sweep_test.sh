#!/usr/bin/env bash
# A sweep on a real (single-node) Slurm cluster, started by the slurm_cluster CTest fixture
# (scripts/slurm/cluster.sh): submitted as a job array, one task killed midway, resubmitted; the
# merged table must equal a local `--jobs 2` run of the same sweep (wall-clock columns aside).
#   slurm_sweep_test.sh OCTANE CLUSTER_DIR WORK_DIR
set -euo pipefail
octane=$1
cluster=$2
work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }

export SLURM_CONF=$cluster/slurm.conf
[[ -f $SLURM_CONF ]] || fail "no cluster in $cluster (the slurm_cluster_start fixture did not run)"
sinfo -h >/dev/null || fail "the cluster in $cluster does not answer"
rm -rf "$work"
mkdir -p "$work"

# Eight points of a double integrator long enough to be killed midway: about 1.7 s each on a quiet
# machine (at 60 s of simulated time, 0.44 s each, a task could finish both its points between two
# polls of squeue).
cat >"$work/sweep.toml" <<'EOF'
[experiment]
name = "slurm_sweep"
duration = 240.0
dt = 0.002
x0 = [1.0, 0.0]
[model]
type = "double_integrator"
[[controllers]]
type = "lqr"
name = "LQR"
[controllers.weights]
q = [1.0, 0.1]
r = [1.0]
[sweep]
[[sweep.grid]]
key = "model.mass"
values = [1.0, 2.0, 3.0, 4.0]
[[sweep.grid]]
key = "controllers[LQR].weights.r"
values = [[1.0], [0.1]]
EOF

wait_for_job() {  # job id, seconds
  local job=$1 limit=$2 start=$SECONDS
  while [[ -n $(squeue -h -j "$job" -o %i 2>/dev/null) ]]; do
    (( SECONDS - start < limit )) || { squeue; fail "job $job still queued after $limit s"; }
    sleep 0.2
  done
}

"$octane" sweep "$work/sweep.toml" --jobs 2 -q -o "$work/local" >/dev/null

out=$("$octane" sweep "$work/sweep.toml" --slurm --submit --slurm-shards 4 --slurm-parallel 2 \
      --slurm-time 00:05:00 -o "$work/slurm")
job=$(sed -n 's/^Submitted job //p' <<<"$out")
[[ -n $job ]] || fail "no job id in: $out"
echo "submitted array job $job"

# Kill the first running task whose octane has started its points (its log has the sweep's
# first line): its points are then midway. squeue reports a task running before its batch script
# starts, and a task killed in that window is requeued by Slurm as a failed launch and runs all
# its points. (A task that finished between squeue and scancel is skipped for the next one.)
start=$SECONDS
killed=""
while [[ -z $killed ]]; do
  (( SECONDS - start < 30 )) || { squeue; fail "no task of job $job could be killed within 30 s"; }
  task=$(squeue -h -j "$job" -t R -o %i 2>/dev/null | head -n 1)
  if [[ -n $task ]] && grep -qs "(shard " "$work/slurm/slurm/logs/$task.log" &&
     scancel --signal=KILL --full "$task" 2>/dev/null; then
    killed=$task
  else
    sleep 0.05
  fi
done
echo "killed task $killed"
wait_for_job "$job" 60

pending=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["counts"]["pending"])' \
          "$work/slurm/sweep.json")
(( pending > 0 )) || fail "the killed task left no point pending (it was not killed midway)"
[[ ! -f $work/slurm/table.csv ]] || fail "tables were merged while points were pending"
echo "$pending points pending after the kill; resubmitting"

job2=$(sbatch --parsable "$work/slurm/slurm/sweep.sbatch")
wait_for_job "$job2" 60
[[ -f $work/slurm/table.csv ]] || { cat "$work"/slurm/slurm/logs/*.log; fail "no merged table after the resubmission"; }

python3 - "$work/local/table.csv" "$work/slurm/table.csv" <<'EOF'
import csv, sys
def rows(path):
    with open(path, newline="") as f:
        table = list(csv.reader(f))
    keep = [i for i, h in enumerate(table[0]) if not h.startswith("compute_")]
    return [[r[i] for i in keep] for r in table]
local, slurm = rows(sys.argv[1]), rows(sys.argv[2])
if len(local) != 9:
    sys.exit(f"FAIL: the local table has {len(local) - 1} rows, expected 8")
if local != slurm:
    sys.exit("FAIL: the Slurm table differs from the local one")
print("the merged Slurm table equals the local --jobs 2 table (8 points)")
EOF
