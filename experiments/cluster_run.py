"""A long generate job on a Ray cluster, with faults: a worker killed, the driver killed, resumed.

Start the cluster first; here, a head and a second node on one machine, one CPU each:

    ray start --head --num-cpus 1 --include-dashboard false --disable-usage-stats
    ray start --address 127.0.0.1:6379 --num-cpus 1 --disable-usage-stats

then (the objects of the job in GRASPSIM_HOME's library, see docs/benchmarks.md)

    python experiments/cluster_run.py --out /data/cluster.h5 --objects all \\
        --grasps-per-object 40 --sampler mixed --actions lift --report cluster.json

What it does, in order:

1. starts the driver, ``graspsim generate --backend ray --ray-address auto`` (its own process);
2. once ``--kill-worker-at`` of the job's units are committed, kills (SIGKILL) one Ray worker
   busy with a unit, named by its process title (``ray::<object>-<chunk>``);
3. once ``--kill-driver-at`` are committed, kills the driver (SIGKILL) and runs the same command
   with ``--resume`` to the end;
4. all along, reads every Ray worker's peak resident memory (``VmHWM`` in /proc) once a second;
5. re-runs ``--sample`` objects (the killed unit's object first) with the local backend into a
   second file and compares the two row for row: pose, width, every label and reason;
6. writes a JSON report: wall times, labelled grasps/s, peak memory per worker, the file's size,
   the kills and the agreement.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

import graspsim  # noqa: F401  (first: chooses the GL backend)
from graspsim.bench import cpu_model
from graspsim.generate import job_from_settings

GRASPSIM = [sys.executable, "-m", "graspsim"]


def job_flags(args: argparse.Namespace, objects: str) -> list[str]:
    return ["--objects", objects, "--grasps-per-object", str(args.grasps_per_object),
            "--sampler", args.sampler, "--uniform-share", str(args.uniform_share),
            "--actions", args.actions, "--seed", str(args.seed)]  # fmt: skip


def committed(out: Path) -> int:
    """Units committed so far (the ``<out>.parts/`` files)."""
    parts = out.with_name(out.name + ".parts")
    return sum(1 for p in parts.glob("*.npz") if not p.name.startswith("."))


def ray_workers() -> dict[int, str]:
    """pid -> process title of this machine's Ray worker processes (``ray::...``, not the
    nodes' agents)."""
    found = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                title = (entry / "cmdline").read_bytes().split(b"\0")[0].decode(errors="replace")
            except OSError:
                continue
            if title.startswith("ray::") and not title.endswith("Agent"):
                found[int(entry.name)] = title
    return found


def peak_rss_bytes(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


class MemoryWatch(threading.Thread):
    """Samples the peak RSS of every Ray worker (and the drivers) once a second."""

    def __init__(self) -> None:
        super().__init__(daemon=True)
        self.workers: dict[int, int] = {}
        self.drivers: dict[int, int] = {}
        self.driver_pids: set[int] = set()
        self.stop = threading.Event()

    def run(self) -> None:
        while not self.stop.wait(1.0):
            for pid in ray_workers():
                if (peak := peak_rss_bytes(pid)) is not None:
                    self.workers[pid] = max(peak, self.workers.get(pid, 0))
            for pid in list(self.driver_pids):
                if (peak := peak_rss_bytes(pid)) is not None:
                    self.drivers[pid] = max(peak, self.drivers.get(pid, 0))


def kill_busy_worker() -> dict:
    """SIGKILL one Ray worker that is running a unit; its pid and the unit it was on."""
    for _ in range(120):
        busy = {pid: t for pid, t in ray_workers().items() if "-" in t and "IDLE" not in t}
        if busy:
            pid, title = sorted(busy.items())[0]
            os.kill(pid, signal.SIGKILL)
            unit = title.removeprefix("ray::").split()[0]
            return {"pid": pid, "unit": unit, "object": unit.rsplit("-", 1)[0]}
        time.sleep(0.5)
    raise SystemExit("error: no Ray worker was busy with a unit for 60 s")


def rows_by_object(path: Path) -> dict[str, dict[str, np.ndarray]]:
    import h5py

    with h5py.File(path, "r") as f:
        names = [n.decode() if isinstance(n, bytes) else str(n) for n in f["objects/name"][:]]
        index = f["grasps/object_index"][:]
        columns = {"pose": f["grasps/pose"][:], "width_m": f["grasps/width_m"][:]}
        for action in f["labels"]:
            columns[f"label/{action}"] = f[f"labels/{action}"][:]
            if f"reasons/{action}" in f:
                columns[f"reason/{action}"] = f[f"reasons/{action}"][:].astype(str)
    return {name: {k: v[index == i] for k, v in columns.items()} for i, name in enumerate(names)}


def compare(cluster: Path, local: Path, names: list[str]) -> dict:
    """Row-for-row agreement of ``local`` with the same objects' rows in ``cluster``."""
    big, small = rows_by_object(cluster), rows_by_object(local)
    rows = labels = label_agree = 0
    differing: list[str] = []
    for name in names:
        a, b = big[name], small[name]
        rows += len(b["pose"])
        same = len(a["pose"]) == len(b["pose"]) and all(
            np.array_equal(a[k], b[k], equal_nan=True) for k in ("pose", "width_m")
        )  # a uniform grasp's width is NaN: it was never measured
        if not same:
            differing.append(f"{name}: grasps differ")
            continue
        for key in b:
            if key.startswith(("label/", "reason/")):
                agree = int(np.sum(a[key] == b[key]))
                if key.startswith("label/"):
                    labels += len(b[key])
                    label_agree += agree
                if agree != len(b[key]):
                    differing.append(f"{name}: {key} {len(b[key]) - agree} of {len(b[key])}")
    return {"objects": len(names), "grasps": rows, "labels": labels,
            "labels_agreeing": label_agree, "differences": differing}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--objects", default="all")
    parser.add_argument("--grasps-per-object", type=int, default=40)
    parser.add_argument("--sampler", default="mixed")
    parser.add_argument("--uniform-share", type=float, default=0.25)
    parser.add_argument("--actions", default="lift")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--kill-worker-at", type=float, default=0.2)
    parser.add_argument("--kill-driver-at", type=float, default=0.5)
    parser.add_argument("--sample", type=int, default=20)
    parser.add_argument("--local-workers", type=int, default=2)
    parser.add_argument("--report", type=Path, required=True)
    args = parser.parse_args()

    settings = {"objects": args.objects, "grasps_per_object": args.grasps_per_object,
                "sampler": args.sampler, "uniform_share": args.uniform_share,
                "actions": args.actions, "seed": args.seed}  # fmt: skip
    job = job_from_settings(settings)
    units = len(job.units())
    names = list(job.objects)
    command = [*GRASPSIM, "generate", *job_flags(args, args.objects), "--backend", "ray",
               "--ray-address", "auto", "-o", str(args.out)]  # fmt: skip
    report: dict = {"command": " ".join(command[2:]), "units": units, "cpu": cpu_model()}
    print(f"{units} units of {len(names)} objects", file=sys.stderr, flush=True)

    watch = MemoryWatch()
    watch.start()
    start = time.monotonic()
    log = Path(f"{args.out}.log").open("w")  # noqa: SIM115  (the drivers' stderr, to the end)
    driver = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=log)
    watch.driver_pids.add(driver.pid)
    while committed(args.out) < args.kill_worker_at * units:
        if driver.poll() is not None:
            raise SystemExit(f"error: the driver ended early (exit {driver.returncode})")
        time.sleep(1.0)
    report["worker_kill"] = {**kill_busy_worker(), "committed": committed(args.out),
                             "at_s": round(time.monotonic() - start, 1)}  # fmt: skip
    print(f"killed worker: {report['worker_kill']}", file=sys.stderr, flush=True)
    while committed(args.out) < args.kill_driver_at * units:
        if driver.poll() is not None:
            raise SystemExit(f"error: the driver ended early (exit {driver.returncode})")
        time.sleep(1.0)
    driver.send_signal(signal.SIGKILL)
    driver.wait()
    report["driver_kill"] = {"committed": committed(args.out),
                             "at_s": round(time.monotonic() - start, 1)}  # fmt: skip
    print(f"killed driver: {report['driver_kill']}", file=sys.stderr, flush=True)
    resumed = subprocess.Popen([*command, "--resume", "--json"], stdout=subprocess.PIPE,
                               stderr=log, text=True)  # fmt: skip
    watch.driver_pids.add(resumed.pid)
    summary, _ = resumed.communicate()
    wall = time.monotonic() - start
    watch.stop.set()
    if resumed.returncode != 0:
        raise SystemExit(f"error: the resumed driver failed (exit {resumed.returncode})")
    report["resume_summary"] = json.loads(summary)
    grasps = int(report["resume_summary"]["n_grasps"])
    report.update({
        "wall_s": round(wall, 1),
        "grasps": grasps,
        "labelled_grasps_per_s": round(grasps / wall, 3),
        "file_bytes": args.out.stat().st_size,
        "ray_workers_seen": len(watch.workers),
        "peak_rss_per_worker_bytes_max": max(watch.workers.values(), default=0),
        "peak_rss_per_worker_bytes_median": int(np.median(list(watch.workers.values()) or [0])),
        "peak_rss_driver_bytes_max": max(watch.drivers.values(), default=0),
    })  # fmt: skip

    # The local re-run: the killed unit's object, then a seeded sample of the others.
    rng = np.random.default_rng(args.seed)
    others = [n for n in names if n != report["worker_kill"]["object"]]
    sample = [report["worker_kill"]["object"], *rng.choice(others, args.sample - 1, replace=False)]
    local = args.out.with_name(args.out.stem + ".local.h5")
    local_command = [*GRASPSIM, "generate", *job_flags(args, ",".join(sample)),
                     "--backend", "local", "--workers", str(args.local_workers),
                     "-o", str(local), "--overwrite", "--json"]  # fmt: skip
    local_start = time.monotonic()
    subprocess.run(local_command, check=True, stdout=subprocess.DEVNULL)
    report["local_rerun"] = {"command": " ".join(local_command[2:]),
                             "wall_s": round(time.monotonic() - local_start, 1),
                             **compare(args.out, local, [str(n) for n in sample])}  # fmt: skip
    args.report.write_text(json.dumps(report, indent=1))
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
