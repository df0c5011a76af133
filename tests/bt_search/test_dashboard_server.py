"""The dashboard's server over HTTP: what it lists, what it refuses, a torn or corrupt log,
a log that grows, the bind address, and the command line's one-line errors."""

from __future__ import annotations

import http.client
import json
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from typing import Any

import pytest

from bt_search.cli import main
from bt_search.dashboard import DashboardServer, open_dashboard
from bt_search.dashboard.synthetic import make_experiment, make_run
from bt_search.io.files import json_line

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _line(evaluation: int, reward: float, phase: str = "mcdags") -> str:
    return json_line({"evaluation": evaluation, "reward": reward, "best_reward": reward,
                      "round": 1, "phase": phase, "tree": "? ( -> ( [coverage] ) )"})


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    top = tmp_path_factory.mktemp("dash")
    served = top / "runs"
    make_run(str(served / "finished"), 60, name="small")
    make_experiment(str(served / "exp"), ["mcdags-sa", "random"], 2, 30)
    torn = served / "torn"  # a run killed mid-line, with a corrupt line inside
    torn.mkdir()
    (torn / "run.json").write_text((served / "finished" / "run.json").read_text())
    (torn / "progress.jsonl").write_text(
        _line(1, 1.0) + _line(2, 2.0) + "{not json\n" + '{"evaluation": "x"}\n' + "[1, 2]\n"
        + _line(2, 9.0) + _line(3, 2.5) + '{"evaluation": 4, "rew')
    broken = served / "broken"  # unreadable best.json, no log
    broken.mkdir()
    (broken / "best.json").write_text("{\"tree\": ")
    (top / "secret").mkdir()
    (top / "secret" / "best.json").write_text('{"secret": true}')
    (top / "secret" / "run.json").write_text("{}")
    os.symlink(top / "secret", served / "link-out")
    os.symlink(served / "finished", served / "link-in")
    return served


@pytest.fixture(scope="module")
def server(folder: pathlib.Path) -> Iterator[DashboardServer]:
    srv = open_dashboard([str(folder)], port=0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()


def _get(srv: DashboardServer, path: str, method: str = "GET",
         headers: dict[str, str] | None = None) -> tuple[int, bytes, dict[str, str]]:
    host, port = srv.server_address[0], srv.server_address[1]
    conn = http.client.HTTPConnection(str(host), port, timeout=30)
    try:
        conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        for k, v in {"Host": f"127.0.0.1:{port}", **(headers or {})}.items():
            conn.putheader(k, v)
        conn.endheaders()
        r = conn.getresponse()
        return r.status, r.read(), dict(r.getheaders())
    finally:
        conn.close()


def _json(srv: DashboardServer, path: str) -> Any:
    status, body, _ = _get(srv, path)
    assert status == 200, (path, status, body[:300])
    return json.loads(body)


def test_the_index_lists_every_run_and_experiment(server: DashboardServer) -> None:
    index = _json(server, "/api/index")
    runs = {r["ref"]: r for r in index["runs"]}
    trials = {f"0/exp/{m}/trial-{k}" for m in ("mcdags-sa", "random") for k in (0, 1)}
    assert set(runs) == {"0/finished", "0/torn", "0/broken"} | trials  # no symlinked folder
    assert [e["ref"] for e in index["experiments"]] == ["0/exp"]
    assert runs["0/finished"]["state"] == "finished"
    assert runs["0/finished"]["evaluations"] == 60
    assert runs["0/finished"]["scenario"] == "small"
    assert runs["0/torn"]["state"] == "interrupted" and runs["0/torn"]["evaluations"] == 3
    assert all(runs[t]["experiment"] == "0/exp" for t in trials)
    assert runs["0/broken"]["problems"] and "best.json" in runs["0/broken"]["problems"][0]
    exp = index["experiments"][0]
    assert (exp["trials_found"], exp["trials_done"], exp["reported"]) == (4, 4, True)
    progress = _json(server, "/api/run?ref=0/finished")["progress"]  # done: no estimate
    assert (progress["evaluations"], progress["fraction"], progress["eta_seconds"],
            progress["elapsed_seconds"]) == (60, 1.0, None, None)


def test_a_torn_and_corrupt_log_shows_what_can_be_read_and_says_so(
        server: DashboardServer) -> None:
    run = _json(server, "/api/run?ref=0/torn")
    text = " ".join(run["problems"])
    assert "3 unreadable line(s)" in text and "line 3" in text
    assert "repeat an evaluation number" in text and "cut off" in text
    assert run["tree"]["source"].startswith("progress.jsonl")
    progress = _json(server, "/api/progress?ref=0/torn&offset=0")
    assert progress["columns"]["evaluation"] == [1, 2, 3]
    assert progress["columns"]["reward"] == [1.0, 2.0, 2.5]  # the repeat of 2 is not shown
    assert _json(server, "/api/progress?ref=0/torn&offset=2")["columns"]["evaluation"] == [3]
    broken = _json(server, "/api/run?ref=0/broken")
    assert any(p.startswith("best.json: unreadable") for p in broken["problems"])


def test_a_growing_log_is_read_from_where_it_was_left(server: DashboardServer,
                                                      folder: pathlib.Path) -> None:
    grow = folder / "grow"
    grow.mkdir()
    (grow / "run.json").write_text((folder / "finished" / "run.json").read_text())
    log = grow / "progress.jsonl"
    log.write_text(_line(1, 1.0) + '{"evaluation": 2, "reward"')  # half a line
    first = _json(server, "/api/progress?ref=0/grow&offset=0")
    assert first["columns"]["evaluation"] == [1]
    with open(log, "a") as f:
        f.write(': 3.0, "best_reward": 3.0}\n' + _line(3, 1.5))
    more = _json(server, f"/api/progress?ref=0/grow&offset=1&generation={first['generation']}")
    assert more["columns"]["evaluation"] == [2, 3] and not more["reset"]
    assert more["columns"]["best"] == [3.0, 1.5]
    log.write_text(_line(1, 5.0))  # replaced by a shorter log: read again from the start
    again = _json(server, f"/api/progress?ref=0/grow&offset=3&generation={more['generation']}")
    assert again["reset"] and again["columns"]["evaluation"] == [1]


@pytest.mark.parametrize("path", [
    "/file/0/../secret/best.json", "/file/0/%2e%2e/secret/best.json",
    "/file/0%2f..%2fsecret%2fbest.json", "/file/..%2fsecret/best.json",
    "/file//etc/passwd", "/file/0//etc/passwd", "/file/%2fetc%2fpasswd",
    "/file/0/link-out/best.json", "/file/0/link-out/run.json", "/file/1/finished/best.json",
    "/file/0/finished/%ff.json", "/file/0/finished/best.json%00.png",
    "/file/0/finished/run.json/", "/file/0/finished", "/file/0/finished/progress.jsonl.lock",
    "/file/0/finished/.lock", "/file/0/finished\\..\\..\\secret\\best.json",
    "/api/run?ref=0/..", "/api/run?ref=/etc", "/api/run?ref=0/link-out",
    "/api/run?ref=0%2F..%2Fsecret", "/api/run?ref=0/exp", "/api/run?ref=0/nothing",
    "/api/run?ref=0/finished&ref=0/torn", "/api/run", "/api/run?ref=%ff",
    "/api/experiment?ref=0/finished", "/api/progress?ref=0/link-out&offset=0",
    "/api/replay?ref=0/link-out&seed=1", "/static/../server.py", "/static/x.js",
    "/../../etc/passwd", "/nothing",
])
def test_paths_outside_the_folders_or_malformed_get_404(server: DashboardServer,
                                                        path: str) -> None:
    status, body, _ = _get(server, path)
    assert status == 404, (path, body[:200])
    assert b"secret" not in body


def test_files_inside_are_served_symlinks_inside_too(server: DashboardServer,
                                                     folder: pathlib.Path) -> None:
    status, body, headers = _get(server, "/file/0/finished/best.json")
    assert status == 200 and json.loads(body)["evaluations"] == 60
    assert headers["X-Content-Type-Options"] == "nosniff"
    assert "default-src 'self'" in headers["Content-Security-Policy"]
    assert _get(server, "/file/0/link-in/best.json")[0] == 200
    overlay = _json(server, "/api/curves?ref=0/link-out&ref=0/..&ref=/etc&ref=0/finished"
                            "&ref=0/exp")["runs"]
    assert [r["ref"] for r in overlay] == ["0/finished"]  # only runs inside are overlaid
    assert overlay[0]["curve"]["x"][0] == 1 and overlay[0]["curve"]["x"][-1] == 60
    status, body, _ = _get(server, "/")
    assert status == 200 and b"/static/app.js" in body and b"http" not in body.split(
        b"<body>")[1]  # nothing from elsewhere


def test_the_page_ships_in_the_package_and_is_revalidated(server: DashboardServer) -> None:
    from bt_search.dashboard.server import STATIC

    page = (ROOT / "bt_search" / "dashboard" / "static" / "index.html").read_text()
    for name in STATIC:
        status, body, headers = _get(server, f"/static/{name}")
        assert status == 200 and body == (ROOT / "bt_search" / "dashboard" / "static" /
                                          name).read_bytes()
        assert name == "index.html" or f"/static/{name}" in page  # the page loads each
        status, body, _ = _get(server, f"/static/{name}", headers={
            "If-None-Match": headers["ETag"]})
        assert (status, body) == (304, b"")


@pytest.mark.parametrize("method", ["POST", "PUT", "DELETE", "PATCH", "OPTIONS"])
def test_it_is_read_only(server: DashboardServer, folder: pathlib.Path, method: str) -> None:
    before = sorted(str(p) for p in folder.rglob("*"))
    for path in ("/api/run?ref=0/finished", "/file/0/finished/best.json", "/"):
        status, _, headers = _get(server, path, method)
        assert status == 405 and headers["Allow"] == "GET, HEAD"
    assert sorted(str(p) for p in folder.rglob("*")) == before
    assert _get(server, "/api/index", "HEAD")[:2] == (200, b"")


def test_while_on_loopback_it_answers_only_loopback_host_names(server: DashboardServer) -> None:
    port = server.server_address[1]
    assert _get(server, "/api/index", headers={"Host": f"localhost:{port}"})[0] == 200
    assert _get(server, "/api/index", headers={"Host": f"[::1]:{port}"})[0] == 200
    for host in ("evil.example", f"evil.example:{port}", "10.1.2.3", ""):
        assert _get(server, "/api/index", headers={"Host": host})[0] == 403, host


def test_the_state_is_running_while_a_process_holds_the_lock(server: DashboardServer,
                                                             folder: pathlib.Path) -> None:
    held = folder / "held"
    held.mkdir()
    (held / "run.json").write_text((folder / "finished" / "run.json").read_text())
    (held / "progress.jsonl").write_text(_line(1, 1.0))
    started = time.time() - 100  # the run began 100 s ago (no checkpoint yet)
    os.utime(held / "run.json", (started, started))
    code = ("import sys, time; from bt_search.io.files import FolderLock; "
            f"lock = FolderLock({str(held)!r}, '.lock', 'test'); print('held', flush=True); "
            "time.sleep(60)")
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                              cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        run = _json(server, "/api/run?ref=0/held")
        assert run["state"] == "running"
        progress = run["progress"]  # 1 of at most 60 evaluations (the run's budget)
        assert (progress["round"], progress["phase"]) == (1, "mcdags")
        assert progress["fraction"] == pytest.approx(1 / 60)
        assert progress["elapsed_seconds"] == pytest.approx(100, abs=10)
        assert progress["eta_seconds"] == pytest.approx(59 * progress["elapsed_seconds"], rel=0.01)
    finally:
        holder.kill()
        holder.wait(timeout=30)
    assert _json(server, "/api/run?ref=0/held")["state"] == "interrupted"


def test_bad_query_values_get_a_one_line_error(server: DashboardServer) -> None:
    for path in ("/api/progress?ref=0/finished&offset=-1",
                 "/api/progress?ref=0/finished&offset=%C2%B2",
                 "/api/progress?ref=0/finished&generation=x",
                 "/api/replay?ref=0/finished&seed=-3", "/api/replay?ref=0/finished&seed=1e3",
                 "/api/replay?ref=0/finished&seed=99999999999999999999"):
        status, body, _ = _get(server, path)
        assert status == 400, path
        assert "expected" in json.loads(body)["error"]


def test_it_binds_the_loopback_address_by_default(folder: pathlib.Path) -> None:
    srv = open_dashboard([str(folder)], port=0)
    try:
        assert srv.server_address[0] == "127.0.0.1"
        assert srv.url == f"http://127.0.0.1:{srv.server_address[1]}/"
    finally:
        srv.server_close()


def _default_sigint() -> None:
    """In the child before it starts Python: SIGINT as a terminal gives it. A test worker
    of pytest-xdist ignores SIGINT, and an ignored signal stays ignored across exec, so
    the command's Ctrl-C would never arrive."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _serve(args: list[str]) -> tuple[str, str, int]:
    proc = subprocess.Popen([sys.executable, "-m", "bt_search", "dashboard", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                            preexec_fn=_default_sigint)
    assert proc.stdout is not None and proc.stderr is not None
    try:
        line = proc.stdout.readline()
        time.sleep(0.2)
    finally:
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    return line, err, proc.returncode


def test_the_command_serves_on_loopback_and_warns_when_told_another_host(
        folder: pathlib.Path) -> None:
    line, err, code = _serve([str(folder), "--port", "0"])
    assert line.startswith("bt-search dashboard: http://127.0.0.1:") and "read-only" in line
    assert err == "" and code == 0
    line, err, code = _serve([str(folder), "--port", "0", "--host", "0.0.0.0"])
    assert line.startswith("bt-search dashboard: http://0.0.0.0:")
    assert err.startswith("warning: --host 0.0.0.0: the dashboard has no login")
    assert code == 0


@pytest.mark.parametrize("argv, message", [
    (["dashboard", "/no/such/folder"], "dashboard /no/such/folder: no such folder"),
    (["dashboard", "README.md"], "dashboard README.md: is not a folder"),
    (["dashboard", ".", "--port", "70000"], "expected a port from 0 to 65535, got 70000"),
    (["dashboard", ".", "--json"], "--json is a flag of dashboard --bench"),
    (["dashboard", ".", "--bench"], "dashboard --bench: it makes its own folders"),
    (["dashboard", ".", "--host", "no-such-host.invalid", "--port", "0"],
     "dashboard --host no-such-host.invalid: not an address of this machine"),
])
def test_bad_input_is_one_line_and_exit_2(argv: list[str], message: str,
                                          capsys: pytest.CaptureFixture[str],
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_a_busy_port_is_one_line(folder: pathlib.Path, capsys: pytest.CaptureFixture[str]
                                 ) -> None:
    srv = open_dashboard([str(folder)], port=0)
    try:
        assert main(["dashboard", str(folder), "--port", str(srv.server_address[1])]) == 2
    finally:
        srv.server_close()
    err = capsys.readouterr().err
    assert "cannot listen there" in err and err.count("\n") == 1


def test_no_folder_and_no_runs_folder_here(tmp_path: pathlib.Path,
                                           capsys: pytest.CaptureFixture[str],
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["dashboard"]) == 2
    assert "no DIR given and runs/ does not exist" in capsys.readouterr().err
