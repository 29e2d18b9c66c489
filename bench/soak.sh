#!/usr/bin/env bash
# Soak (docs/safety.md, "Soak"): two long runs of the built program.
#  1. STEPS (default 10^6) env steps of IDM+MOBIL with resets on scenarios/mixed.yaml (one
#     `lidarad eval` of enough episodes, seeds from 20000 on); the resident memory of the process
#     is sampled every SAMPLE seconds against the env steps done (the sum of episodes.csv's lengths)
#     and printed at the first sample past 10^4 steps and at the end, with the growth between.
#  2. TRAIN_STEPS (default 50,000) of SAC training on scenarios/straight_net.yaml with a checkpoint
#     every CHECKPOINT_EVERY steps, killed with SIGKILL KILLS times (default 5) at random moments
#     (uniform in [KILL_MIN, KILL_MAX] s after each start, default 5-25 s: SAC runs ~400 steps/s here,
#     so a checkpoint comes every ~5 s) and resumed with --resume each time; at
#     the end, the step count and episodes of the last checkpoint, and the train records of
#     metrics.jsonl: steps missing, steps logged twice, the episode counter never going back.
#   bench/soak.sh [memory|kill|both]     (default both)
#   OUT=dir (default runs/soak)  LIDARAD=path (default build/apps/lidarad)  SEED=n (kill moments)
#   MAP_CACHE=n (default: eval's own, 32): compiled maps kept in memory; every soak episode is a
#     new map, so with the cache the RSS rises while it fills (about 130k steps on mixed)
set -euo pipefail
cd "$(dirname "$0")/.."
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
lidarad=${LIDARAD:-build/apps/lidarad}
what=${1:-both}
out=${OUT:-runs/soak}
STEPS=${STEPS:-1000000}
SAMPLE=${SAMPLE:-5}
TRAIN_STEPS=${TRAIN_STEPS:-50000}
CHECKPOINT_EVERY=${CHECKPOINT_EVERY:-2000}
KILLS=${KILLS:-5}
KILL_MIN=${KILL_MIN:-5}
KILL_MAX=${KILL_MAX:-25}
RANDOM=${SEED:-14}
mkdir -p "$out"

rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
steps_done() {  # sum of the length column of an episodes.csv
  [ -f "$1" ] || { echo 0; return; }
  awk -F, 'NR == 1 {for (i = 1; i <= NF; ++i) if ($i == "length") c = i; next} {s += $c} END {print s + 0}' "$1"
}

memory_soak() {
  local dir="$out/memory" episodes
  rm -rf "$dir"
  mkdir -p "$dir"
  episodes=$(( STEPS / 100 + 1 ))  # more than enough (episodes are longer); stopped at STEPS
  "$lidarad" eval --policy idm-mobil --scenario scenarios/mixed.yaml --seed 20000 --episodes "$episodes" \
    ${MAP_CACHE:+--map-cache "$MAP_CACHE"} --out "$dir/run" > "$dir/eval.log" 2>&1 &
  local pid=$! first="" steps rss
  echo "seconds,env_steps,rss_kb" > "$dir/rss.csv"
  local t0=$SECONDS
  while kill -0 "$pid" 2>/dev/null; do
    sleep "$SAMPLE"
    steps=$(steps_done "$dir/run/episodes.csv")
    rss=$(rss_kb "$pid")
    [ "$rss" -gt 0 ] || break
    echo "$((SECONDS - t0)),$steps,$rss" >> "$dir/rss.csv"
    if [ -z "$first" ] && [ "$steps" -ge 10000 ]; then first="$steps,$rss"; fi
    if [ "$steps" -ge "$STEPS" ]; then kill "$pid"; break; fi
  done
  wait "$pid" 2>/dev/null || true
  local last
  last=$(tail -1 "$dir/rss.csv")
  echo "memory soak: first sample past 10^4 steps (steps,rss kB): ${first:-none}; last (s,steps,rss kB): $last"
  if [ -n "$first" ]; then
    awk -F, -v a="${first#*,}" -v b="${last##*,}" 'BEGIN {printf "memory soak: RSS growth %.2f %%\n", 100 * (b - a) / a}'
  fi
}

kill_soak() {
  local dir="$out/kill"
  rm -rf "$dir"
  mkdir -p "$dir"
  printf 'hidden_sizes: [64, 64]\nbatch_size: 64\nwarmup_steps: 1000\nreplay_capacity: 50000\n' > "$dir/sac.yaml"
  local args=(train --agent sac --scenario scenarios/straight_net.yaml --config "$dir/sac.yaml" --density 0.1
              --steps "$TRAIN_STEPS" --checkpoint-every "$CHECKPOINT_EVERY" --eval-every 0 --eval-episodes 2
              --log-every 1000 --out "$dir/run")
  local k wait_s pid
  for ((k = 0; k <= KILLS; ++k)); do
    echo "--- start $k ---" >> "$dir/train.log"
    "$lidarad" "${args[@]}" >> "$dir/train.log" 2>&1 &
    pid=$!
    args=(train --resume "$dir/run")
    if [ "$k" -lt "$KILLS" ]; then
      wait_s=$(( KILL_MIN + RANDOM % (KILL_MAX - KILL_MIN + 1) ))
      sleep "$wait_s"
      if kill -0 "$pid" 2>/dev/null; then
        kill -KILL "$pid"
        wait "$pid" 2>/dev/null || true
        echo "kill $((k + 1)) after ${wait_s} s: latest $(cat "$dir/run/checkpoints/latest" 2>/dev/null || echo none)" | tee -a "$dir/kills.log"
      else
        wait "$pid" || true
        echo "start $k ended by itself before its kill" | tee -a "$dir/kills.log"
      fi
    else
      wait "$pid"
    fi
  done
  grep -h "resumed" "$dir/train.log" | tee -a "$dir/kills.log" || true
  # the train records of metrics.jsonl (one per --log-every 1000 steps): each step once, none
  # missing, and the episode counter never going back
  /usr/bin/python3 - "$dir/run" "$TRAIN_STEPS" <<'PY' | tee -a "$dir/kills.log"
import collections, json, os, sys
run, total = sys.argv[1], int(sys.argv[2])
latest = open(os.path.join(run, "checkpoints", "latest")).read().split()[0]
t = json.load(open(os.path.join(run, "checkpoints", latest, "trainer.json")))
print("kill soak: last checkpoint %s: env_steps %d (asked %d), episodes %d" % (latest, t["env_steps"], total, t["episodes"]))
records = [json.loads(l) for l in open(os.path.join(run, "metrics.jsonl")) if l.strip()]
train = [r for r in records if r.get("type") == "train"]
steps = collections.Counter(r["env_step"] for r in train)
expected = set(range(1000, total + 1, 1000))
missing = sorted(expected - set(steps))
twice = sorted(s for s, n in steps.items() if n > 1)
episodes = {}
for r in train:
    episodes.setdefault(r["env_step"], r["episodes"])
ordered = [episodes[s] for s in sorted(episodes)]
print("kill soak: %d train records, steps missing %s, logged more than once %s (rows the killed run wrote after its last checkpoint), episode counter monotone: %s"
      % (len(train), missing or "none", twice or "none", all(a <= b for a, b in zip(ordered, ordered[1:]))))
PY
}

case "$what" in
  memory) memory_soak ;;
  kill) kill_soak ;;
  both) memory_soak; kill_soak ;;
  *) echo "usage: bench/soak.sh [memory|kill|both]" >&2; exit 2 ;;
esac
