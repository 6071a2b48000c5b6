#!/usr/bin/env bash
# How a rebar policy does at scale (issue #17): meshes and teams larger than any it trained on
# (30x30 and 40x40, 15 to 25 executors), the policy's plans against the GA's at equal wall time
# and at longer limits, every plan scored by E[C] over the same SVTNN realizations. Prints one
# row per (mesh, team, method) and, per case, the GA's first time limit whose plan matches the
# policy's best E[C].
#
#   scripts/rebar-scale.sh POLICY_ID [MODELS_DIR] [OUT_DIR]
#
# MODELS_DIR holds the policy and the svtnn artifact it trained on (`latest`). GA limits:
# the policy's own best-of-16 time, then 1, 5, 20 and 60 s; about 10 minutes in all.
# BATCHES=B splits transport, marking and bar placing into B batches each (`[task]`
# `*_batches`); without it one transport and one marking task head every critical path.
set -euo pipefail
policy=${1:?usage: $0 POLICY_ID [MODELS_DIR] [OUT_DIR]}
models=${2:-models}
out=${3:-target/rebar-scale}
hrc=${HRC:-target/release/hrc}
realizations=${REALIZATIONS:-2000}
batches=${BATCHES:-1}
mkdir -p "$out"
now() { date +%s.%N; }
field() { python3 -c 'import json,sys; d=json.load(open(sys.argv[1]))["data"]; print(d[sys.argv[2]])' "$@"; }
printf '%-6s %-10s %-16s %8s %9s %9s\n' mesh team method seconds planned "E[C]" | tee "$out/table.txt"
for n in 30 40; do
  pipe="$out/mesh$n.toml"
  sed -e "s/^main_bars = .*/main_bars = $n/" \
    -e "s/^distribution_bars = .*/distribution_bars = $n\\ntransport_batches = $batches\\nmarking_batches = $batches\\nmain_bar_batches = $batches\\ndistribution_bar_batches = $batches/" \
    pipelines/default.toml > "$pipe"
  for team in 5W+2P+8T 7W+3P+10T 8W+3P+14T; do
    run() { # method-name, then hrc schedule flags
      local name=$1; shift
      local f="$out/$n-$team-${name// /_}.json"
      local t0 t1
      t0=$(now); "$hrc" -q --json schedule --pipeline "$pipe" --team "$team" --models "$models" "$@" --out "$f" > /dev/null; t1=$(now)
      "$hrc" -q --json evaluate --pipeline "$pipe" --team "$team" --models "$models" --schedule "$f" \
        --realizations "$realizations" > "$f.eval"
      python3 - "$n" "$team" "$name" "$t0" "$t1" "$f" "$f.eval" <<'PY' | tee -a "$out/table.txt"
import json, sys
n, team, name, t0, t1, plan, ev = sys.argv[1:]
planned = json.load(open(plan))["makespan"]
e = json.load(open(ev))["data"]
mean = e.get("mean", e.get("expected"))
print(f"{n + 'x' + n:<6} {team:<10} {name:<16} {float(t1) - float(t0):8.2f} {planned:9.1f} {mean:9.1f}")
PY
    }
    run "policy greedy" --method policy --policy "$policy"
    t0=$(now)
    run "policy best16" --method policy --policy "$policy" --sample 16 --judge 200
    t1=$(now)
    # The GA at the policy's wall time (its best of 16, planning and scoring included), then longer.
    equal=$(python3 -c "import sys; print(max(0.05, float(sys.argv[2]) - float(sys.argv[1])))" "$t0" "$t1")
    for limit in "$equal" 1 5 20 60; do
      run "ga ${limit:0:5}s" --method ga --time-limit "$limit"
    done
  done
done
python3 - "$out/table.txt" <<'PY'
import sys, collections
rows = [l.split() for l in open(sys.argv[1]).read().splitlines()[1:]]
cases = collections.OrderedDict()
for r in rows:
    mesh, team, method = r[0], r[1], " ".join(r[2:-3])
    cases.setdefault((mesh, team), []).append((method, float(r[-3]), float(r[-1])))
for (mesh, team), ms in cases.items():
    best = dict((m, e) for m, _, e in ms)["policy best16"]
    ga = [(m, t, e) for m, t, e in ms if m.startswith("ga")]
    match = min((t for m, t, e in ga if e <= best), default=None)
    when = f"after {match:.1f} s" if match is not None else "not within 60 s"
    print(f"{mesh} {team}: GA matches the policy's best-of-16 E[C] {best:.0f} {when}")
PY
