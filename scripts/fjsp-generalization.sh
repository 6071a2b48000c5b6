#!/usr/bin/env bash
# How a job-shop policy generalizes in size (issue #16): random shops of the training generator,
# larger than any it trained on, planned greedily and as the best of 100 samples, against the
# GA's plan after 60 s as the reference. Prints one row per shop and the mean gaps.
#
#   scripts/fjsp-generalization.sh POLICY_ID [MODELS_DIR] [OUT_DIR]
#
# The shops are `hrc debug random-fjsp --seed 16` (3 each of 20x10, 30x10, 50x20); the GA's
# makespans are kept in OUT_DIR/ga-<shop>.json and reused on a second run (9 minutes the first).
set -euo pipefail
policy=${1:?usage: $0 POLICY_ID [MODELS_DIR] [OUT_DIR]}
models=${2:-models}
out=${3:-target/fjsp-generalization}
hrc=${HRC:-target/release/hrc}
mkdir -p "$out"
for size in "20 10" "30 10" "50 20"; do
  set -- $size
  [ -e "$out/shops/r$1x$2-1.fjs" ] || "$hrc" -q debug random-fjsp --jobs "$1" --machines "$2" --count 3 --seed 16 --out "$out/shops" >/dev/null
done
makespan() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["data"]["makespan"])' "$1"; }
now() { date +%s.%N; }
printf '%-10s %6s %8s %8s %8s %8s %9s\n' shop ga60s greedy gap "best100" gap "seconds"
rows=()
for f in "$out"/shops/*.fjs; do
  n=$(basename "$f" .fjs)
  [ -s "$out/ga-$n.json" ] || "$hrc" --json schedule --instance "$f" --method ga --time-limit 60 --models "$out/store" > "$out/ga-$n.json"
  t0=$(now); "$hrc" --json schedule --instance "$f" --method policy --policy "$policy" --models "$models" > "$out/greedy-$n.json"; t1=$(now)
  "$hrc" --json schedule --instance "$f" --method policy --policy "$policy" --models "$models" --sample 100 > "$out/best-$n.json"; t2=$(now)
  ga=$(makespan "$out/ga-$n.json"); g=$(makespan "$out/greedy-$n.json"); b=$(makespan "$out/best-$n.json")
  python3 - "$n" "$ga" "$g" "$b" "$t0" "$t1" "$t2" <<'PY'
import sys
n, ga, g, b, t0, t1, t2 = sys.argv[1], *map(float, sys.argv[2:])
print(f"{n:<10} {ga:6.0f} {g:8.0f} {100*(g-ga)/ga:7.1f}% {b:8.0f} {100*(b-ga)/ga:7.1f}% {t1-t0:4.1f}/{t2-t1:4.1f}")
PY
done | tee "$out/table.txt"
python3 - "$out/table.txt" <<'PY'
import sys, collections
by = collections.defaultdict(list)
for line in open(sys.argv[1]):
    f = line.split()
    by[f[0].split('-')[0]].append((float(f[3].rstrip('%')), float(f[5].rstrip('%'))))
for size, v in by.items():
    print(f"{size}: mean gap to the GA at 60 s: greedy {sum(a for a, _ in v)/len(v):.1f}%, best of 100 {sum(b for _, b in v)/len(v):.1f}%")
PY
