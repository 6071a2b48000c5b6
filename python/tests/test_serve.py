"""`hrc serve` driven by a Python client with the standard library only (heavy tier).

A site's script in another language: it starts a run from the committed schedule with a
bearer token, asks what to start, starts it, finishes it, is refused a contradiction, and
after `kill -9` and a restart finds the same state. HRC_BIN names the binary, HRC_MODELS the
store (copied, so the test writes nothing into it).
"""

import json
import os
import secrets
import shutil
import signal
import subprocess
import urllib.error
import urllib.request

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def start(tmp_path, token_file):
    binary = os.environ.get("HRC_BIN", os.path.join(ROOT, "target", "debug", "hrc"))
    proc = subprocess.Popen(
        [binary, "--models", str(tmp_path / "models"), "serve", "--listen", "127.0.0.1:0",
         "--token-file", str(token_file), "--state", str(tmp_path / "state"),
         "--field", str(tmp_path / "field")],
        stdout=subprocess.PIPE, cwd=tmp_path, text=True,
    )
    line = proc.stdout.readline()
    base = next(w for w in line.split() if w.startswith("http://"))
    return proc, base


def call(base, token, method, path, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data, method=method)
    req.add_header("Authorization", f"Bearer {token}")
    req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=30) as resp:
            return resp.status, json.loads(resp.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def test_a_python_site_runs_a_schedule_and_survives_kill_9(tmp_path):
    models = os.environ.get("HRC_MODELS", os.path.join(ROOT, "models"))
    shutil.copytree(models, tmp_path / "models")
    token = secrets.token_hex(16)
    token_file = tmp_path / "token"
    token_file.write_text(token + "\n")
    proc, base = start(tmp_path, token_file)
    try:
        status, run = call(base, token, "POST", "/runs", {"schedule": "latest"})
        assert status == 201, run
        rid = run["run"]
        status, nxt = call(base, token, "GET", f"/runs/{rid}/next")
        assert status == 200 and nxt["start"], nxt
        for n, pair in enumerate(nxt["start"]):
            ev = {"event_id": f"s{n}", "t": 0, "kind": "started", **pair}
            assert call(base, token, "POST", f"/runs/{rid}/events", ev)[0] == 200
        first = nxt["start"][0]
        done = {"event_id": "f0", "t": 120.5, "kind": "finished", "task": first["task"]}
        assert call(base, token, "POST", f"/runs/{rid}/events", done)[0] == 200
        again = {"event_id": "f1", "t": 121, "kind": "finished", "task": first["task"]}
        status, refused = call(base, token, "POST", f"/runs/{rid}/events", again)
        assert status == 409 and "already finished" in refused["error"], refused
        status, before = call(base, token, "GET", f"/runs/{rid}")
        assert status == 200 and before["finished"] == 1, before
        assert call(base, "x" * 32, "GET", f"/runs/{rid}")[0] == 401
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    proc, base = start(tmp_path, token_file)
    try:
        status, after = call(base, token, "GET", f"/runs/{rid}")
        assert status == 200
        assert after == before
        # The finished worker subtask is in the run's field annotations.
        csv = (tmp_path / "field" / "runs" / f"{rid}.csv").read_text().splitlines()
        assert csv[0] == "video,worker,label,start_s,end_s,units"
        assert len(csv) == 1 + sum(1 for w in after["work"] if w["end"] is not None
                                   and w["executor"].startswith("W"))
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
