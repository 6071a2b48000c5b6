#!/bin/bash
# Push and pull throughput of the committed store (models/) against moto's S3 server on
# 127.0.0.1, through `hrc artifacts push|pull`: prints both commands' own summary lines.
set -euo pipefail
cd "$(dirname "$0")/../.."
hrc=${CARGO_TARGET_DIR:-target}/debug/hrc
moto=${HRC_MOTO_SERVER:-moto_server}
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
"$moto" -H 127.0.0.1 -p "$port" >/dev/null 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true; rm -rf "$work"' EXIT
work=$(mktemp -d)
for _ in $(seq 100); do
    python3 -c "import socket; socket.create_connection(('127.0.0.1',$port),1)" 2>/dev/null && break
    sleep 0.1
done
curl -fsS -X PUT "http://127.0.0.1:$port/hrc" >/dev/null 2>&1 || python3 -c "
import urllib.request; urllib.request.urlopen(urllib.request.Request('http://127.0.0.1:$port/hrc', method='PUT'))"
export AWS_ENDPOINT_URL=http://127.0.0.1:$port AWS_ALLOW_HTTP=true AWS_REGION=us-east-1 \
    AWS_ACCESS_KEY_ID=testing AWS_SECRET_ACCESS_KEY=testing HRC_REMOTE=s3://hrc/bench
cp -r models "$work/models"
du -sb "$work/models" | awk '{printf "committed store: %.1f MB\n", $1/1e6}'
"$hrc" --models "$work/models" artifacts push | tail -1
"$hrc" --models "$work/pulled" artifacts pull | tail -1
