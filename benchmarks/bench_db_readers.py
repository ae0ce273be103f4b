"""Queries beside a writer: query and write latency with reads in BEGIN IMMEDIATE (before issue 15) vs deferred.

A SQLite store (WAL, the app's pragmas) holds 20 sessions of 12 trials (11 successes, a fall). One writer
process commits analysis-result batches in a loop (2000 rows per transaction, as `i3sa analyze --session`
stores a session's results); three reader processes run `sessions` and `show latest` queries back to back
(`conductor.results.queries`), as the query commands and the TUI's results browser do beside a running session. Two
configurations, same process layout: `immediate` reads the way the store did before (every read transaction
began with BEGIN IMMEDIATE, taking the write lock), `deferred` is `Store.open(readonly=True)` now (a WAL
snapshot, no lock). Reported per configuration: queries answered, worst and 99th-percentile query latency,
worst write-commit latency, locked errors; and the ratios deferred / immediate.
Run: `python -m benchmarks bench_db_readers` (or `make bench BENCH=db_readers`).
"""

from __future__ import annotations

import multiprocessing as mp
import sys
import tempfile
import time
from pathlib import Path

DURATION_S = 10.0
READERS = 3
BATCH_ROWS = 2000


def _seed(url: str) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
    from session_rows import make_robot, make_session

    from db.store import Store

    store = Store.open(url)
    robot = make_robot(store, "sim-reemc", 0.86)
    for k in range(20):
        make_session(store, robot, ["success"] * 11 + ["fall"], minutes=k)
    store.close()


def _reader(url: str, mode: str, go, out) -> None:
    from conductor.results import queries
    from db.errors import DatabaseUnavailable
    from db.store import Store

    store = Store.open(url, readonly=True) if mode == "deferred" else Store.open(url)
    if mode == "immediate":
        store._readers = store._sessions  # reads begin with BEGIN IMMEDIATE, as before issue 15
    latencies, locked = [], 0
    out.put(("ready", [], 0))
    go.wait()
    stop_at = time.monotonic() + DURATION_S
    while time.monotonic() < stop_at:
        start = time.perf_counter()
        try:
            queries.list_sessions(store)
            queries.show_session(store, "latest")
        except DatabaseUnavailable:
            locked += 1
        latencies.append(time.perf_counter() - start)
    store.close()
    out.put(("reader", latencies, locked))


def _writer(url: str, go, out) -> None:
    from db.store import Store

    store = Store.open(url)
    session_id = store.list_sessions()[0].id
    run = store.create_analysis_run(session_id, "bench")
    rows = [{"scope": "trial", "key": f"k{i}", "value": float(i), "data": "[]"} for i in range(BATCH_ROWS)]
    latencies = []
    out.put(("ready", [], 0))
    go.wait()
    stop_at = time.monotonic() + DURATION_S
    while time.monotonic() < stop_at:
        start = time.perf_counter()
        store.add_results(run.id, rows)
        latencies.append(time.perf_counter() - start)
    store.close()
    out.put(("writer", latencies, 0))


def measure(mode: str) -> dict:
    """One configuration: a fresh store, one writer and READERS readers for DURATION_S."""
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'i3sa.db'}"
        _seed(url)
        ctx = mp.get_context("spawn")
        out, go = ctx.Queue(), ctx.Event()
        procs = [ctx.Process(target=_writer, args=(url, go, out))]
        procs += [ctx.Process(target=_reader, args=(url, mode, go, out)) for _ in range(READERS)]
        for p in procs:
            p.start()
        for _ in procs:  # every process has imported and opened its store
            assert out.get(timeout=300)[0] == "ready"
        go.set()
        results = [out.get(timeout=DURATION_S + 120) for _ in procs]
        for p in procs:
            p.join()
    reads = sorted(x for kind, lat, _ in results if kind == "reader" for x in lat)
    writes = [x for kind, lat, _ in results if kind == "writer" for x in lat]
    return {"mode": mode, "queries": len(reads), "worst_query_s": max(reads), "p99_query_s": reads[int(0.99 * len(reads))],
            "worst_write_s": max(writes), "writes": len(writes),
            "locked": sum(locked for kind, _, locked in results if kind == "reader")}


def main() -> int:
    rows = [measure("immediate"), measure("deferred")]
    print(f"{'reads':<10} {'queries':>7} {'worst query':>11} {'p99 query':>9} {'worst write':>11} {'writes':>6} "
          f"{'locked':>6}")
    for r in rows:
        print(f"{r['mode']:<10} {r['queries']:>7} {r['worst_query_s']:>10.3f}s {r['p99_query_s']:>8.3f}s "
              f"{r['worst_write_s']:>10.3f}s {r['writes']:>6} {r['locked']:>6}")
    before, after = rows
    print(f"deferred / immediate: worst query x{after['worst_query_s'] / before['worst_query_s']:.2f}, "
          f"p99 query x{after['p99_query_s'] / before['p99_query_s']:.2f}, "
          f"worst write x{after['worst_write_s'] / before['worst_write_s']:.2f}, "
          f"queries x{after['queries'] / max(before['queries'], 1):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
