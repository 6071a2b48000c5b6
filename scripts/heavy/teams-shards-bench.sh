#!/bin/bash
# The size-10 team study on one machine and as 4 shards with a file:// remote (BENCHMARKS.md):
# wall time and peak memory of each run, the merge, and the byte-for-byte check. One run each,
# back to back; shards run one after another here, as 4 machines would run them at once.
set -euo pipefail
cd "$(dirname "$0")/../.."
H=${HRC:-${CARGO_TARGET_DIR:-target}/debug/hrc}
M=$(mktemp -d /var/tmp/hrc-teams-bench.XXXXXX); trap 'rm -rf "$M"' EXIT
R=file://$M/remote
P=$(cat models/policies/latest); S=$(cat models/svtnn/latest)
cp -r models $M/one
$H --quiet --models $M/one --remote $R artifacts push $P
t() { /usr/bin/time -f "%e s wall, %M KB max RSS" "$@" 2>&1 >/dev/null | tail -1; }
echo "one machine, pruned: $(t $H --quiet --models $M/one teams --sizes 10 --policy $P --svtnn $S)"
cp -r models $M/one-np
echo "one machine, --no-prune: $(t $H --quiet --models $M/one-np teams --sizes 10 --no-prune --policy $P --svtnn $S)"
for i in 0 1 2 3; do
  echo "shard $i/4: $(t $H --quiet --models $M/s$i --remote $R teams --sizes 10 --policy $P --svtnn $S --shard $i/4 --push)"
done
echo "merge: $(t $H --quiet --models $M/merge --remote $R teams merge --shards 4 --sizes 10 --policy $P --svtnn $S)"
a=$(cat $M/one/teams/latest); b=$(cat $M/merge/teams/latest)
echo "ids: one $a merge $b"
diff -r -x manifest.json $M/one/teams/$a $M/merge/teams/$b && echo "payload identical"
python3 -c "import json; d=json.load(open('$M/one/teams/$a/teams.json')); print('planned', d['planned_teams'], 'pruned', d['pruned_teams'])"
for i in 0 1 2 3; do python3 -c "import json,glob; f=glob.glob('$M/s$i/teams-shard/*/shard.json')[0]; print('shard $i teams', len(json.load(open(f))['teams']))"; done
