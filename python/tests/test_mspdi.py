"""An MSPDI export read back by a real client, MPXJ (heavy tier, `make test-heavy`).

hrc plans the pipeline's 15x15 case, writes the schedule JSON, the instance and the Microsoft
Project XML; MPXJ (Java, through JPype) reads the XML, and every task, resource, assignment,
link and time must be the schedule's. HRC_BIN names the binary, HRC_MODELS the store.
"""

import datetime
import json
import os
import subprocess

import jpype
import mpxj  # noqa: F401  (puts MPXJ's jars on the class path)

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
START = datetime.datetime(2026, 1, 5, 8, 0, 0)


def hrc(*args):
    binary = os.environ.get("HRC_BIN", os.path.join(ROOT, "target", "debug", "hrc"))
    models = os.environ.get("HRC_MODELS", os.path.join(ROOT, "models"))
    subprocess.run(
        [binary, "--quiet", "--models", models, *args], check=True, capture_output=True, cwd=ROOT
    )


def when(java_time):
    return datetime.datetime.fromisoformat(str(java_time))


def test_mpxj_reads_back_the_schedules_tasks_resources_assignments_links_and_times(tmp_path):
    out, xml, inst = tmp_path / "s.json", tmp_path / "s.xml", tmp_path / "i.json"
    hrc(
        "schedule", "--method", "ga", "--time-limit", "1", "--out", str(out),
        "--export-instance", str(inst), "--export", "mspdi", str(xml),
        "--project-start", START.isoformat(),
    )
    schedule = json.loads(out.read_text())
    instance = json.loads(inst.read_text())
    if not jpype.isJVMStarted():
        jpype.startJVM()
    from org.mpxj.reader import UniversalProjectReader

    project = UniversalProjectReader().read(str(xml))
    tasks = {str(t.getName()).split(" ")[0]: t for t in project.getTasks() if t.getUniqueID() != 0}
    assert len(tasks) == len(schedule["assignments"]) == len(instance["tasks"])
    resources = sorted(str(r.getName()) for r in project.getResources() if r.getName() is not None)
    assert resources == sorted(e["id"] for e in instance["executors"])
    assert len(list(project.getResourceAssignments())) == len(schedule["assignments"])
    preds = {t["id"]: sorted(t.get("predecessors", [])) for t in instance["tasks"]}
    for a in schedule["assignments"]:
        t = tasks[a["task"]]
        assert when(t.getStart()) == START + datetime.timedelta(seconds=round(a["start"])), a
        assert when(t.getFinish()) == START + datetime.timedelta(seconds=round(a["end"])), a
        names = [str(x.getResource().getName()) for x in t.getResourceAssignments()]
        assert names == [a["executor"]], a
        linked = sorted(str(r.getPredecessorTask().getName()).split(" ")[0] for r in t.getPredecessors())
        assert linked == preds[a["task"]], a["task"]
        p95 = datetime.datetime.fromisoformat(str(t.getText(1)))
        assert p95 >= START + datetime.timedelta(seconds=round(a["end"])) - datetime.timedelta(seconds=1)
    finish = when(project.getProjectProperties().getFinishDate())
    assert finish == START + datetime.timedelta(seconds=round(schedule["makespan"]))
