#!/bin/sh
# The README's benchmark tables on the test split, from one command: run (or resume) every row, then
# print the paired tables with their digests.
#
#   benchmarks/test_tables.sh [OUT]        (default out/test_tables; WORKERS=2, FINDER, PY override)
#
# The ground-truth camera (`perfect`), a 160x120 Kinect, the default budget of 1000 decision steps:
# - 100 houses (10000-10099): Finder, both ablations, Finder+, Finder with OtO over 1.5 m, VLFM-style,
#   L3MVN-style and the Oracle;
# - the first 30 of them: CoW-style, the random walk and Eq. 3 as printed;
# - the shuffled layout's first 100 houses: Finder and Finder without StO;
# - all 200 test houses: Finder and L3MVN-style (the first 100 are the first step's rows, resumed).
# Each `finder bench` resumes from its results file, so an interrupted run continues where it stopped
# (`--retry-failed` reruns rows that failed). 1,290 episodes in all, 10.7 core-hours summed over their wall
# times at commit 1f1df3d (part of them beside other work). Two at a time on 2 otherwise idle cores, a frontier
# method's episode took 23-36 s on average (50-55 ms a decision step) and the Oracle's 4 s.
set -eu
OUT=${1:-out/test_tables}
FINDER=${FINDER:-.venv/bin/finder}
PY=${PY:-.venv/bin/python}
WORKERS=${WORKERS:-2}
bench() { "$FINDER" bench --suite table1 --split test --kinect 160x120 --workers "$WORKERS" --retry-failed "$@"; }

bench --episodes 100 --out "$OUT/main" \
  --methods finder finder_no_sto finder_no_oto finder_plus finder_oto_local vlfm l3mvn oracle
bench --episodes 30 --out "$OUT/base30" --methods cow random_walk finder_eq3_literal
bench --episodes 100 --layout shuffled --out "$OUT/shuffled" --methods finder finder_no_sto
bench --episodes 200 --out "$OUT/main" --methods finder l3mvn

echo "== 100 test houses"
"$PY" benchmarks/paired_table.py "$OUT/main/results_semantic.jsonl" --steps 500 750 \
  --methods finder finder_no_sto finder_no_oto finder_plus finder_oto_local vlfm l3mvn oracle
echo "== the first 30 of them"
"$PY" benchmarks/paired_table.py "$OUT/main/results_semantic.jsonl" "$OUT/base30/results_semantic.jsonl" \
  --methods finder finder_no_sto finder_eq3_literal l3mvn vlfm cow random_walk oracle
echo "== Finder and L3MVN-style on all 200 test houses"
"$PY" benchmarks/paired_table.py "$OUT/main/results_semantic.jsonl" --steps 500 750 --methods finder l3mvn
echo "== 100 shuffled test houses"
"$PY" benchmarks/paired_table.py "$OUT/shuffled/results_shuffled.jsonl" --steps 500 750
