# Copyright (c) 2026 The vo authors. BSD-3-Clause.
"""Run a preset on many sequences, one Dask task per sequence.

    python3 -m vo.batch --config FILE --out DIR [--workers N | --scheduler ADDRESS]
                        [--euroc] SEQDIR...

Each sequence SEQDIR writes DIR/<folder name of SEQDIR>/ with exactly the
files vo_run writes, first into a hidden temporary folder renamed when the
run is complete, so a killed worker leaves no half-written result (Dask runs
its task again elsewhere). A sequence whose folder already exists is skipped,
so a rerun completes what is missing. DIR/summary.csv has one row per
sequence: status (ok, skipped, failed), frames, failed frames, t_err and
r_err when there is ground truth, ms per frame and a message.

Without --scheduler a local cluster of N worker processes (one thread each,
N = the number of cores) runs the tasks; --scheduler tcp://host:8786 uses an
existing cluster (dask-scheduler + dask-worker, dask-jobqueue, Kubernetes...)
whose workers can import vo and read the same paths. See docs/batch.md.
"""

import argparse
import csv
import json
import logging
import os
import pathlib
import shutil
import sys
import uuid

SUMMARY_COLUMNS = ["sequence", "status", "frames", "failed_frames", "t_err_pct",
                   "r_err_deg_per_m", "ms_per_frame", "message"]
TMP_MARK = ".tmp-"
UNUSABLE_PREFIX = "unusable frame: "  # vo::kUnusableFramePrefix, stats.csv failure_reason


def sequence_names(dirs):
    """The output folder name of each sequence: its folder's name. Two
    sequences with one name would write one folder: an error."""
    names = [pathlib.Path(d).resolve().name for d in dirs]
    seen = {}
    for d, n in zip(dirs, names):
        if n in seen:
            raise ValueError(f"{seen[n]} and {d} would both write '{n}/': rename one folder")
        seen[n] = d
    return names


def summarize_output(folder):
    """The summary row of a completed output folder, read from its files
    (the same for a sequence run now and one completed by an earlier run)."""
    folder = pathlib.Path(folder)
    with open(folder / "trajectory_kitti.txt") as f:
        frames = sum(1 for line in f if line.strip())
    with open(folder / "stats.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    failed = sum(1 for r in rows if r["success"] != "1")
    unusable = [r for r in rows if r["failure_reason"].startswith(UNUSABLE_PREFIX)]
    processed = [r for r in rows if not r["failure_reason"].startswith(UNUSABLE_PREFIX)]
    timed = [float(r["total_ms"]) for r in processed[1:]]  # as vo_run: the first frame excluded
    row = {"frames": frames, "failed_frames": failed, "t_err_pct": "", "r_err_deg_per_m": "",
           "ms_per_frame": f"{sum(timed) / len(timed):.3f}" if timed else "", "message": ""}
    if (folder / "eval.json").exists():
        e = json.loads((folder / "eval.json").read_text())
        for key in ("t_err_pct", "r_err_deg_per_m"):
            row[key] = "" if e.get(key) is None else f"{e[key]:.6g}"
    if unusable:
        first = unusable[0]
        row["message"] = (f"{len(unusable)} unusable frame(s), first frame {first['frame']}: "
                          f"{first['failure_reason'][len(UNUSABLE_PREFIX):]}")
    return row


def run_sequence(config, seq_dir, out_dir, name, euroc=False):
    """The task of one sequence (runs on a worker): vo.run into a temporary
    folder, renamed to OUT/NAME when complete. Returns the summary row; a
    sequence that cannot run (bad data) is a row with status failed and the
    library's message, not an exception (Dask would retry it for nothing)."""
    import vo
    vo.set_num_threads(1)  # one sequence per worker thread: no OpenCV threads on top
    out_dir = pathlib.Path(out_dir)
    final = out_dir / name
    if final.is_dir():  # completed by an earlier attempt of this task
        return dict(summarize_output(final), sequence=name, status="ok")
    tmp = out_dir / f".{name}{TMP_MARK}{uuid.uuid4().hex}"
    source = {"euroc": seq_dir} if euroc else {"kitti": seq_dir}
    try:
        summary = vo.run(config, out=tmp, **source)
    except vo.Error as e:
        shutil.rmtree(tmp, ignore_errors=True)
        return failed_row(name, str(e))
    if summary["stopped"]:
        shutil.rmtree(tmp, ignore_errors=True)
        return failed_row(name, summary["stop_reason"])
    try:
        os.rename(tmp, final)
    except OSError:
        if not final.is_dir():  # not a finished twin attempt: a real error
            raise
        shutil.rmtree(tmp, ignore_errors=True)
    return dict(summarize_output(final), sequence=name, status="ok")


def failed_row(name, message):
    return {"sequence": name, "status": "failed", "frames": "", "failed_frames": "",
            "t_err_pct": "", "r_err_deg_per_m": "", "ms_per_frame": "", "message": message}


def remove_temporaries(out_dir, names):
    """Temporary folders of these sequences left by killed attempts."""
    for name in names:
        for p in pathlib.Path(out_dir).glob(f".{name}{TMP_MARK}*"):
            shutil.rmtree(p, ignore_errors=True)


def write_summary(out_dir, rows):
    """DIR/summary.csv, replaced atomically (rows in command-line order)."""
    path = pathlib.Path(out_dir) / "summary.csv"
    tmp = path.with_name(f".summary.csv{TMP_MARK}{os.getpid()}")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=SUMMARY_COLUMNS, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in SUMMARY_COLUMNS})
    os.replace(tmp, path)


class Progress:
    """A bar over sequences on a terminal; one line per sequence otherwise."""

    def __init__(self, total, stream=sys.stderr):
        self.total, self.done, self.failed, self.stream = total, 0, 0, stream
        self.tty = stream.isatty()

    def update(self, row):
        self.done += 1
        self.failed += row["status"] == "failed"
        line = f"{row['sequence']}: {row['status']}" + (f" ({row['message']})" if row["message"] else "")
        if self.tty:
            width = 30
            fill = width * self.done // max(self.total, 1)
            self.stream.write(f"\r\033[K{line}\n[{'#' * fill}{'.' * (width - fill)}] "
                              f"{self.done}/{self.total} sequences, {self.failed} failed")
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(f"vo.batch: {self.done}/{self.total} {line}\n")
        self.stream.flush()


def make_client(args):
    """A client of the cluster at --scheduler, or of a new local cluster of
    --workers single-thread worker processes."""
    from distributed import Client, LocalCluster
    if args.scheduler:
        return Client(args.scheduler)
    # Dask makes glibc return freed memory at once (MALLOC_TRIM_THRESHOLD_=64 KiB);
    # the image-sized buffers freed and re-allocated per frame then page-fault
    # every time (vo_run on 17 KITTI frames with that setting: 22 -> 30 ms per
    # frame), so the local workers keep up to 256 MiB.
    import dask
    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_":
                          256 << 20}):
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
    client = Client(cluster)
    client._vo_local_cluster = cluster  # closed with the client (see run_all)
    return client


def run_all(args, names):
    """Submits the sequences that are not complete yet; returns the rows in
    command-line order."""
    out = pathlib.Path(args.out)
    rows = {}
    todo = []
    for seq, name in zip(args.sequences, names):
        if (out / name).is_dir():
            rows[name] = dict(summarize_output(out / name), sequence=name, status="skipped")
        else:
            todo.append((seq, name))
    progress = Progress(len(names))
    for name in names:
        if name in rows:
            progress.update(rows[name])
    ordered = lambda: [rows[n] for n in names if n in rows]  # noqa: E731
    write_summary(out, ordered())
    if not todo:
        return ordered()
    from distributed import as_completed
    remove_temporaries(out, [n for _, n in todo])
    client = make_client(args)
    try:
        futures = {}
        for seq, name in todo:
            f = client.submit(run_sequence, str(pathlib.Path(args.config).resolve()),
                              str(pathlib.Path(seq).resolve()), str(out.resolve()), name,
                              args.euroc, key=f"vo-batch-{name}-{uuid.uuid4().hex[:8]}", pure=False)
            futures[f] = name
        for f in as_completed(list(futures)):
            name = futures[f]
            try:
                row = f.result()
            except Exception as e:  # the task died on every try (KilledWorker) or a bug
                row = failed_row(name, f"{type(e).__name__}: {e}")
            rows[name] = row
            progress.update(row)
            write_summary(out, ordered())
    finally:
        client.close()
        cluster = getattr(client, "_vo_local_cluster", None)
        if cluster is not None:
            cluster.close()
        remove_temporaries(out, [n for _, n in todo])
    return ordered()


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog="python3 -m vo.batch",
        description="Run a vo preset on many sequences, one Dask task per sequence, writing "
                    "OUT/<sequence folder name>/ (vo_run's files) and OUT/summary.csv. "
                    "Completed sequences are skipped on a rerun.")
    p.add_argument("--config", required=True, help="pipeline preset (YAML), e.g. configs/best.yaml")
    p.add_argument("--out", required=True, help="output folder (created)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                       help="local cluster of N single-thread worker processes (default: cores)")
    where.add_argument("--scheduler", help="address of an existing Dask scheduler, "
                                           "e.g. tcp://host:8786")
    p.add_argument("--euroc", action="store_true",
                   help="the sequences are EuRoC/ASL folders (default: KITTI odometry layout)")
    p.add_argument("sequences", nargs="+", metavar="SEQDIR", help="sequence folders")
    args = p.parse_args(argv)
    if args.workers < 1:
        p.error("--workers must be >= 1")
    if not os.path.isfile(args.config):
        p.error(f"--config {args.config}: no such file")
    return args


def main(argv=None):
    """Command-line entry; returns the exit status (0: every sequence ok or
    skipped, 1: some failed, 2: bad arguments)."""
    args = parse_args(argv)
    try:
        names = sequence_names(args.sequences)
    except ValueError as e:
        print(f"vo.batch: {e}", file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    rows = run_all(args, names)
    failed = [r for r in rows if r["status"] == "failed"]
    print(f"{len(rows)} sequences: {len(rows) - len(failed)} complete, {len(failed)} failed; "
          f"{os.path.join(args.out, 'summary.csv')}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
