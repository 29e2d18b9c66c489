#!/usr/bin/env bash
# Env steps/s through the Python binding against build/bench/bench_env (C++), in one run and
# interleaved (C++ repeat, Python repeat, ...) so that both see the same machine load; prints each
# pair and the median Python/C++ ratios (issue 15's target: >= 0.9), and the share of the Python
# loop's time spent inside the C++ DrivingEnv::step (measured in the Python process itself).
#   bench/bench_python_env.sh [SCENARIO] [DENSITY] [STEPS] [REPEATS]
#   defaults: scenarios/roundabout_net.yaml 0.2 5000 5
set -euo pipefail
cd "$(dirname "$0")/.."
SCENARIO=${1:-scenarios/roundabout_net.yaml}
DENSITY=${2:-0.2}
STEPS=${3:-5000}
REPEATS=${4:-5}
BUILD=${BUILD_DIR:-build}
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo} PYTHONPATH=$BUILD/python OMP_NUM_THREADS=1
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for ((r = 0; r < REPEATS; r++)); do
  # bench_env's repeat 0 uses seeds 1000 / 5000; the Python repeat r uses 1000 + 100 r / 5000 + 100 r,
  # so each pair runs the same episodes
  "$BUILD/bench/bench_env" --scenario "$SCENARIO" --density "$DENSITY" --steps "$STEPS" --repeats 1 |
    sed -n 's/^repeat 0: idm-mobil \([0-9]*\) steps\/s, random \([0-9]*\) steps\/s.*/cpp \1 \2/p' >> "$out"
  /usr/bin/python3 bench/bench_python_env.py --scenario "$SCENARIO" --density "$DENSITY" --steps "$STEPS" \
      --repeats 1 --first-repeat 0 |
    sed -n 's/.*python idm-mobil \([0-9]*\) steps\/s, python random \([0-9]*\) steps\/s.*idm-mobil \([0-9.]*\), random \([0-9.]*\)$/py \1 \2 \3 \4/p' >> "$out"
done
/usr/bin/python3 - "$out" "$SCENARIO" "$DENSITY" "$STEPS" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
cpp = [(float(r[1]), float(r[2])) for r in rows if r[0] == "cpp"]
py = [(float(r[1]), float(r[2])) for r in rows if r[0] == "py"]
inside = [(float(r[3]), float(r[4])) for r in rows if r[0] == "py"]
print(f"{sys.argv[2]}, density {sys.argv[3]}, {sys.argv[4]} steps per policy and repeat, {len(cpp)} pairs")
print("pair  C++ idm  Py idm  ratio   C++ random  Py random  ratio")
for i, (c, p) in enumerate(zip(cpp, py)):
    print(f"{i:4d}  {c[0]:7.0f}  {p[0]:6.0f}  {p[0] / c[0]:5.2f}   {c[1]:10.0f}  {p[1]:9.0f}  {p[1] / c[1]:5.2f}")
ri = statistics.median(p[0] / c[0] for c, p in zip(cpp, py))
rr = statistics.median(p[1] / c[1] for c, p in zip(cpp, py))
print(f"median ratio Python/C++: idm-mobil {ri:.2f}, random {rr:.2f} (target >= 0.9)")
# the same question inside one process, free of the load drifting between the two programs: the
# share of the Python loop's wall-clock time spent inside the C++ step (the rest is the binding,
# the Python policy or random draw, and the loop); bench_env's own loop adds its policy call only
print("median share of the Python loop inside DrivingEnv::step: idm-mobil %.3f, random %.3f"
      % (statistics.median(i[0] for i in inside), statistics.median(i[1] for i in inside)))
PY
