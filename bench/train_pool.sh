# Shared by bench/learning_ladder.sh and bench/rawm_sweep.sh (sourced, not run): the `lidarad train`
# command of one run directory, and a pool that runs such commands side by side.

# train_command TAG BIN DIR STEPS ARGS...: resumes DIR when it holds a checkpoint, else trains a new
# run with ARGS into DIR; output appended to DIR.log (a resumed run keeps the log of its earlier
# sessions), a failure reported on stderr under TAG.
train_command() {
  local tag=$1 bin=$2 dir=$3 steps=$4 cmd
  shift 4
  if [ -d "$dir/checkpoints" ]; then
    cmd="$bin --threads 1 train --resume $dir --steps $steps"
  else
    cmd="$bin --threads 1 train $* --steps $steps --out $dir"
  fi
  echo "$cmd >> $dir.log 2>&1 || echo '$tag: run failed: $dir (see $dir.log)' >&2"
}

# run_pool JOBS COMMAND...: runs the commands, JOBS side by side.
run_pool() {
  local jobs=$1
  shift
  printf '%s\n' "$@" | xargs -d '\n' -P "$jobs" -I{} bash -c {}
}
