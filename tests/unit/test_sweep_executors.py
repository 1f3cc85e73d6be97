"""PointStore and the sweep executors: identical results on every executor, resume, kills."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest
import sweep_fixtures
from pandas.testing import assert_frame_equal
from sweep_fixtures import log_lines, make_frame, make_tasks, slow_first

from gocfdr_des.errors import ScenarioError
from gocfdr_des.results.point_store import BadPointFile, PointStore, validate_key
from gocfdr_des.studies.executors import Task, default_workers, run_tasks

TESTS_DIR = Path(sweep_fixtures.__file__).resolve().parent


def expected(task: Task) -> pd.DataFrame:
    """What ``make_frame`` returns for a task, computed without logging or sleeping."""
    return make_frame({**task.payload, "log": None, "sleep": 0.0})


def expected_frames(tasks: list[Task]) -> list[pd.DataFrame]:
    return [expected(task) for task in tasks]


def assert_frames_equal(got: list[pd.DataFrame], want: list[pd.DataFrame]) -> None:
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        assert_frame_equal(g, w)


def assert_store_holds(store: PointStore, tasks: list[Task]) -> None:
    assert store.keys() == sorted(task.key for task in tasks)
    assert sorted(p.name for p in store.points_dir.iterdir()) == [
        f"{task.key}.parquet" for task in sorted(tasks, key=lambda t: t.key)
    ]
    for task, frame in zip(tasks, expected_frames(tasks), strict=True):
        assert_frame_equal(store.read(task.key), frame)


# --- PointStore ---------------------------------------------------------------------------


def test_store_round_trip_and_read_all_order(tmp_path: Path) -> None:
    store = PointStore(tmp_path / "out")
    assert store.points_dir == tmp_path / "out" / "points"
    assert store.keys() == [] and store.read_manifest() is None
    tasks = make_tasks(3)
    frames = expected_frames(tasks)
    for task, frame in zip(tasks, frames, strict=True):
        assert store.write(task.key, frame) == store.points_dir / f"{task.key}.parquet"
    assert store.has("p001") and not store.has("p999")
    assert store.keys() == ["p000", "p001", "p002"]
    assert_frame_equal(store.read("p001"), frames[1])
    order = ["p002", "p000"]
    assert_frame_equal(store.read_all(order), pd.concat([frames[2], frames[0]], ignore_index=True))
    assert_frame_equal(store.read_all(), pd.concat(frames, ignore_index=True))
    with pytest.raises(KeyError, match="p999"):
        store.read("p999")


def test_store_ignores_temp_files_and_failed_writes_leave_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    store = PointStore(tmp_path)
    store.write("a", expected(make_tasks(1)[0]))
    # What a process killed mid-write leaves behind: a partial file under a temp name.
    (store.points_dir / ".b.parquet.x1y2z3.tmp").write_bytes(b"PAR1 partial")
    (store.points_dir / "notes.txt").write_text("not a point")
    assert store.keys() == ["a"]

    import pyarrow as pa
    import pyarrow.parquet as pq

    real_write = pq.write_table

    def broken(table: object, handle: object, **kwargs: object) -> None:
        if isinstance(handle, pa.BufferOutputStream):  # the in-memory checksum pass
            return real_write(table, handle, **kwargs)
        handle.write(b"PAR1 half a file")  # type: ignore[attr-defined]
        raise OSError("disk full")

    monkeypatch.setattr(pq, "write_table", broken)
    with pytest.raises(OSError, match="disk full"):
        store.write("c", pd.DataFrame({"x": [1]}))
    assert not store.has("c")
    assert sorted(p.name for p in store.points_dir.iterdir()) == [
        ".b.parquet.x1y2z3.tmp",
        "a.parquet",
        "notes.txt",
    ]


@pytest.mark.parametrize("key", ["", "a/b", "../escape", "has space", "ünï", "a\\b", "x" * 201])
def test_bad_keys_are_rejected(tmp_path: Path, key: str) -> None:
    with pytest.raises(ScenarioError, match="point key"):
        validate_key(key)
    with pytest.raises(ScenarioError, match="point key"):
        PointStore(tmp_path).write(key, pd.DataFrame({"x": [1]}))
    assert not (tmp_path / "points").exists() or not any((tmp_path / "points").iterdir())


def test_undecodable_pandas_metadata_is_a_bad_point_file(tmp_path: Path) -> None:
    """A flipped byte in the footer's pandas metadata (which pyarrow decodes only when it
    converts the rows) is a bad point file, not an escaping UnicodeDecodeError."""
    store = PointStore(tmp_path)
    path = store.write("p", pd.DataFrame({"x": [1.0, 2.0]}))
    table = pq.read_table(path)
    metadata = {**table.schema.metadata, b"pandas": b"\xff\xfe not utf-8"}
    pq.write_table(table.replace_schema_metadata(metadata), path)
    with pytest.raises(BadPointFile, match="rows cannot be read back"):
        store.read("p")


def test_manifest_and_check_compatible(tmp_path: Path) -> None:
    store = PointStore(tmp_path)
    store.check_compatible("abc")  # no manifest yet: accepted
    store.write_manifest({"config_hash": "abc", "points": 3})
    assert store.read_manifest() == {"config_hash": "abc", "points": 3}
    assert [p.name for p in tmp_path.iterdir()] == ["manifest.json"]
    store.check_compatible("abc")
    with pytest.raises(ScenarioError, match="another configuration") as info:
        store.check_compatible("def")
    assert isinstance(info.value, ValueError)
    assert "'abc'" in str(info.value) and "'def'" in str(info.value)
    store.manifest_path.write_text("{not json")
    with pytest.raises(ScenarioError, match="not valid JSON"):
        store.read_manifest()


# --- executors ----------------------------------------------------------------------------


def test_serial_and_processes_give_identical_frames_in_task_order(tmp_path: Path) -> None:
    tasks = make_tasks(6)
    want = expected_frames(tasks)
    serial_store = PointStore(tmp_path / "serial")
    serial = run_tasks(tasks, slow_first, store=serial_store, executor="serial", progress=False)
    assert_frames_equal(serial, want)
    assert_store_holds(serial_store, tasks)
    for workers in (1, 2):
        store = PointStore(tmp_path / f"processes{workers}")
        got = run_tasks(
            tasks, slow_first, store=store, executor="processes", workers=workers, progress=False
        )
        assert_frames_equal(got, serial)
        assert_store_holds(store, tasks)
        assert_frame_equal(
            store.read_all([t.key for t in tasks]), pd.concat(want, ignore_index=True)
        )


def test_fresh_workers_every_few_tasks_give_the_same_frames() -> None:
    tasks = make_tasks(3)  # two pools: 2 tasks, then 1
    got = run_tasks(
        tasks, slow_first, executor="processes", workers=2, tasks_per_worker=1, progress=False
    )
    assert_frames_equal(got, expected_frames(tasks))


def test_without_store_and_empty_sweep() -> None:
    tasks = make_tasks(3)
    assert_frames_equal(
        run_tasks(tasks, make_frame, executor="serial", progress=False), expected_frames(tasks)
    )
    assert run_tasks([], make_frame, progress=False) == []


@pytest.mark.slow
def test_dask_local_cluster_matches_serial(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    tasks = make_tasks(6)
    serial = run_tasks(tasks, make_frame, executor="serial", progress=False)
    with (
        distributed.LocalCluster(n_workers=2, processes=False, dashboard_address=None) as cluster,
        distributed.Client(cluster, set_as_default=False) as client,
    ):
        store = PointStore(tmp_path / "client")
        got = run_tasks(
            tasks, slow_first, store=store, executor="dask", dask_client=client, progress=False
        )
        assert_frames_equal(got, serial)
        assert_store_holds(store, tasks)
        assert client.status == "running"  # a client passed in is left open

        store = PointStore(tmp_path / "address")
        got = run_tasks(
            tasks,
            make_frame,
            store=store,
            executor="dask",
            dask_address=cluster.scheduler_address,
            progress=False,
        )
        assert_frames_equal(got, serial)
        assert_store_holds(store, tasks)

        store = PointStore(tmp_path / "error")
        with pytest.raises(RuntimeError, match="point 0 failed on purpose"):
            run_tasks(
                make_tasks(3, sleep=0.2, fail_at=0),
                make_frame,
                store=store,
                executor="dask",
                dask_client=client,
                progress=False,
            )
        assert not store.has("p000")


def test_resume_skips_finished_points(tmp_path: Path) -> None:
    log = tmp_path / "calls.log"
    tasks = make_tasks(5, log=log)
    store = PointStore(tmp_path / "out")
    run_tasks(tasks[:2] + tasks[3:4], make_frame, store=store, executor="serial", progress=False)
    assert log_lines(log) == [0, 1, 3]
    got = run_tasks(tasks, make_frame, store=store, executor="serial", resume=True, progress=False)
    assert log_lines(log) == [0, 1, 3, 2, 4]  # only the missing points ran
    assert_frames_equal(got, expected_frames(tasks))
    again = run_tasks(
        tasks, make_frame, store=store, executor="processes", workers=2, resume=True, progress=False
    )
    assert log_lines(log) == [0, 1, 3, 2, 4]  # everything resumed: no pool work at all
    assert_frames_equal(again, got)
    # Without resume every point is recomputed and rewritten.
    run_tasks(tasks[:1], make_frame, store=store, executor="serial", progress=False)
    assert log_lines(log) == [0, 1, 3, 2, 4, 0]


def test_progress_bar_counts_resumed_points(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    tasks = make_tasks(5)
    store = PointStore(tmp_path)
    run_tasks(tasks[:2], make_frame, store=store, executor="serial", progress=False)
    assert capsys.readouterr().err == ""
    run_tasks(tasks, make_frame, store=store, executor="serial", resume=True, desc="demo")
    err = capsys.readouterr().err
    assert "demo" in err and "2/5" in err and "5/5" in err


@pytest.mark.parametrize("executor", ["serial", "processes"])
def test_error_propagates_and_finished_points_stay_stored(tmp_path: Path, executor: str) -> None:
    tasks = make_tasks(4, fail_at=2)
    store = PointStore(tmp_path)
    with pytest.raises(RuntimeError, match="point 2 failed on purpose"):
        run_tasks(tasks, make_frame, store=store, executor=executor, workers=1, progress=False)
    finished = store.keys()
    assert "p002" not in finished
    if executor == "serial":
        assert finished == ["p000", "p001"]
    for key in finished:  # whatever finished first reads back whole
        assert_frame_equal(store.read(key), expected(tasks[int(key[1:])]))
    fixed = make_tasks(4)
    got = run_tasks(fixed, make_frame, store=store, executor="serial", resume=True, progress=False)
    assert_frames_equal(got, expected_frames(fixed))


def test_bad_options_are_scenario_errors(tmp_path: Path) -> None:
    tasks = make_tasks(2)
    with pytest.raises(
        ScenarioError, match=r"unknown executor 'proceses'.*did you mean 'processes'"
    ):
        run_tasks(tasks, make_frame, executor="proceses", progress=False)
    with pytest.raises(ScenarioError, match="unknown executor 'gpu'; expected one of") as info:
        run_tasks(tasks, make_frame, executor="gpu", progress=False)
    assert "did you mean" not in str(info.value)
    with pytest.raises(ScenarioError, match="workers must be a positive integer"):
        run_tasks(tasks, make_frame, workers=0, progress=False)
    with pytest.raises(ScenarioError, match="only used with executor 'dask'"):
        run_tasks(tasks, make_frame, dask_address="tcp://127.0.0.1:1", progress=False)
    with pytest.raises(ScenarioError, match="resume needs a results store"):
        run_tasks(tasks, make_frame, executor="serial", resume=True, progress=False)
    dup = [tasks[0], Task(index=1, key=tasks[0].key, payload=tasks[1].payload)]
    with pytest.raises(ScenarioError, match="more than one task"):
        run_tasks(dup, make_frame, executor="serial", progress=False)
    bad = [Task(index=0, key="a/b", payload=tasks[0].payload)]
    with pytest.raises(ScenarioError, match="point key 'a/b'"):
        run_tasks(bad, make_frame, store=PointStore(tmp_path), executor="serial", progress=False)
    assert not (tmp_path / "points").exists()


def test_dask_missing_points_to_the_cluster_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)  # makes `import distributed` fail
    with pytest.raises(ScenarioError, match=r"pip install 'gocfdr-des\[cluster\]'"):
        run_tasks(make_tasks(1), make_frame, executor="dask", progress=False)


def test_default_workers() -> None:
    assert default_workers() == (os.cpu_count() or 1) >= 1


# --- a sweep killed with SIGKILL resumes to the uninterrupted result ----------------------


@pytest.mark.slow
@pytest.mark.skipif(sys.platform == "win32", reason="SIGKILL is POSIX")
def test_killed_sweep_leaves_only_complete_points_and_resumes(tmp_path: Path) -> None:
    n, sleep = 20, 0.1
    store = PointStore(tmp_path / "out")
    log = tmp_path / "calls.log"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(TESTS_DIR), os.environ.get("PYTHONPATH", "")]),
    }
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sweep_fixtures",
            str(store.directory),
            str(n),
            str(sleep),
            str(log),
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 60
        while len(list(store.points_dir.glob("*.parquet"))) < 5:
            assert proc.poll() is None, f"sweep exited early: {proc.stderr.read().decode()}"  # type: ignore[union-attr]
            assert time.monotonic() < deadline, "sweep made no progress"
            time.sleep(0.01)
        proc.kill()  # SIGKILL: no cleanup handlers run
        assert proc.wait(timeout=10) == -9
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stderr.close()  # type: ignore[union-attr]

    tasks = make_tasks(n, sleep=sleep, log=log)
    by_key = {task.key: task for task in tasks}
    finished = store.keys()
    assert 5 <= len(finished) < n
    for path in store.points_dir.glob("*.parquet"):
        key = path.name.removesuffix(".parquet")
        assert key in finished
        pq.read_metadata(path)  # a complete Parquet file: footer present and valid
        assert_frame_equal(store.read(key), expected(by_key[key]))
    assert set(finished) <= {t.key for t in tasks}

    calls_before = len(log_lines(log))
    got = run_tasks(tasks, make_frame, store=store, executor="serial", resume=True, progress=False)
    assert len(log_lines(log)) - calls_before == n - len(finished)
    assert_frames_equal(got, expected_frames(tasks))
    assert store.keys() == sorted(by_key)
