"""Issue 12 targets: the figures of issue 12 (item 5) beside their targets, from one run.

Every figure is measured in this run, and every ratio uses two measurements taken one after
the other in it (the same repeat), so both sides see the same machine load:

- whole process, `entry-sim run human-cargo --quiet --timing` (the console script, interpreter
  start-up and imports included) / AMAT's whole process (`python bench/amat_entry.py` in
  `.venv-amat`: the same entry as AMAT's 3-DOF with the same ballistic coefficient): <= 1.5;
- our stepping phase (`stepping_s` of `--timing`) / AMAT's propagation (`propagation_s` of
  amat_entry.py, AMAT's import and set-up excluded): <= 3;
- `--mode ros` steps/s / the two-exchange ping-pong ceiling, half the raw in-process lean
  ping-pong round-trip rate (`bench/lockstep.py` ping_pong: a lockstep step makes two round
  trips): >= 0.7. The ros runs stop at 60 km (`--ros-stop-altitude-m`), to keep the bench short;
- `--mode ros-processes` real-time factor over the stepping phase, dt 0.05 s, the whole entry
  to the ground: >= 25x;
- start-up to step 0 (`startup_s`: process start, interpreter and imports included) of each
  mode; the target is on ros-processes: <= 3 s;
- peak RSS of any one process of any run (`peak_rss_mb`, a ros-processes run's node processes
  included, each counted alone): <= 300 MB.

The VM this was written on is noisy (1.5-4x between runs minutes apart), so each measurement is
repeated 3 times (`--repeats`), interleaved (direct, AMAT, ping-pong, ros, ros-processes, then
again), and the median printed with the range; a figure is met when its median is. Each run gets
its own ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST. Without AMAT (offline: `make
bench` could not install it) the two AMAT rows are skipped, not failed. The figures are also
written as JSON (`bench/out/targets.json`, or `--json PATH`) to compare runs.

Run: `python bench/targets.py [--repeats 3] [--json PATH]` from the project venv (`make bench`
runs it first). 70-90 s on 2 cores with the compiled kernel (69-91 s over four runs on
2026-12-17; 3 min 37 s before it), most of it the three ros-processes entries.
"""

from __future__ import annotations

import argparse
import datetime
import itertools
import json
import os
import platform
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
ENTRY_SIM = Path(sys.executable).with_name("entry-sim")
"""The console script of the venv this runs in (what a user runs)."""
GRAM_TABLE = ROOT / "packages" / "atmosphere" / "atmosphere" / "data" / "mars-gram-avg.dat"
POINT_MASS_CD = 1.55
"""AMAT's drag coefficient: the rigid 16 m vehicle's hypersonic CD (as bench/performance.py)."""
MISSION = "human-cargo"
REPEATS = 3
ROS_STOP_M = 60_000.0
DT_S = 0.05
PING_PONG_ROUND_TRIPS = 2000
TIMEOUT_S = 600.0
DEFAULT_JSON = BENCH / "out" / "targets.json"

_DOMAINS = itertools.count(os.getpid() % 101)


@dataclass
class Figure:
    """One row of the table: a measured value (median, range over the repeats) and its target."""

    key: str
    label: str
    unit: str
    op: str
    """'<=' or '>=', or '' for a figure without a target."""
    threshold: float | None
    values: list[float]
    note: str = ""
    largest: bool = False
    """The value is the largest of the runs (peak RSS), not their median."""

    @property
    def value(self) -> float | None:
        if not self.values:
            return None
        return max(self.values) if self.largest else statistics.median(self.values)

    def met(self, value: float | None) -> bool | None:
        if value is None or self.threshold is None:
            return None
        return value <= self.threshold if self.op == "<=" else value >= self.threshold

    @property
    def runs_met(self) -> int:
        return sum(bool(self.met(v)) for v in self.values)

    @property
    def skipped(self) -> bool:
        return not self.values and self.note.startswith("skipped")

    def as_json(self) -> dict[str, Any]:
        return {
            **asdict(self), "value": self.value,
            "range": [min(self.values), max(self.values)] if self.values else None,
            "target": f"{self.op} {self.threshold:g}" if self.threshold is not None else None,
            "met": self.met(self.value), "runs_met": self.runs_met,
        }


# ---------------------------------------------------------------- running one measurement


def _env() -> dict[str, str]:
    """This process's environment with a fresh ROS domain (1-101) for one run, localhost only."""
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(next(_DOMAINS) % 101 + 1)
    return env


def _run(cmd: list[str]) -> tuple[float, subprocess.CompletedProcess[str]]:
    """Run `cmd` in its own ROS domain; (whole-process wall time s, its result).

    On a time-out the child is interrupted by its pid (entry-sim reaps its node processes on
    SIGINT, and they get SIGTERM if it dies), then killed by its pid.
    """
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
    try:
        out, err = proc.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGINT)
        try:
            out, err = proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
        err += f"\ntimed out after {TIMEOUT_S:g} s"
    wall = time.perf_counter() - start
    return wall, subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def _error(result: subprocess.CompletedProcess[str]) -> dict[str, Any]:
    lines = result.stderr.strip().splitlines() or [f"exit code {result.returncode}"]
    return {"error": lines[-1]}


def entry_sim_run(mode: str, overrides: list[str]) -> dict[str, Any]:
    """`entry-sim run human-cargo --mode MODE --quiet --timing`: its timing, plus `process_s`."""
    with tempfile.TemporaryDirectory() as tmp:
        timing = Path(tmp) / "timing.json"
        sets = [arg for o in overrides for arg in ("--set", o)]
        wall, result = _run([str(ENTRY_SIM), "run", MISSION, "--mode", mode, "--quiet",
                             "--timing", str(timing), *sets])
        if result.returncode != 0 or not timing.exists():
            return _error(result)
        figures: dict[str, Any] = json.loads(timing.read_text())
    figures["process_s"] = wall
    return figures


def amat_arguments() -> list[str]:
    """amat_entry.py's arguments for the mission: the same entry state and ballistic coefficient."""
    from entry_mission.build import build
    from entry_sim import missions

    config = missions.get(MISSION, [])
    area = build(config).vehicle.geometry.reference_area_m2
    e = config.entry
    beta = config.vehicle.mass_kg / (POINT_MASS_CD * area)
    return [str(GRAM_TABLE), str(config.vehicle.mass_kg), str(beta), str(area), str(e.altitude_m),
            str(e.velocity_mps), str(e.flight_path_angle_deg), str(config.simulation.dt_s)]


def amat_python() -> str | None:
    """An interpreter that can import AMAT: $ENTRY_SIM_AMAT_PYTHON, or .venv-amat's."""
    env = os.environ.get("ENTRY_SIM_AMAT_PYTHON")
    python = env or str(ROOT / ".venv-amat" / "bin" / "python")
    if not Path(python).exists():
        return None
    probe = subprocess.run([python, "-c", "import AMAT"], capture_output=True, timeout=120, check=False)
    return python if probe.returncode == 0 else None


def amat_run(python: str, arguments: list[str]) -> dict[str, Any]:
    """AMAT's whole process (`process_s`) and its own figures (propagation_s, import_s, ...)."""
    wall, result = _run([python, str(BENCH / "amat_entry.py"), *arguments])
    if result.returncode != 0:
        return _error(result)
    figures: dict[str, Any] = json.loads(result.stdout.strip().splitlines()[-1])
    figures.setdefault("propagation_s", figures["wall_s"])
    figures["import_setup_s"] = figures.get("import_s", 0.0) + figures.get("setup_s", 0.0)
    figures["process_s"] = wall
    return figures


def ping_pong_run() -> dict[str, Any]:
    """The raw in-process ping-pong (lean nodes, as the lockstep nodes run) in a fresh process."""
    _, result = _run([sys.executable, __file__, "--ping-pong-child"])
    if result.returncode != 0:
        return _error(result)
    return dict(json.loads(result.stdout.strip().splitlines()[-1]))


def _ping_pong_child() -> None:
    sys.path.insert(0, str(BENCH))
    from lockstep import ping_pong

    rate = ping_pong(PING_PONG_ROUND_TRIPS, two_processes=False, lean=True)
    print(json.dumps({"round_trips_per_s": rate}))


# ---------------------------------------------------------------- the repeats and the figures


def measure(repeats: int, ros_stop_m: float, amat: str | None) -> dict[str, list[dict[str, Any]]]:
    """Every run, `repeats` times, interleaved: each repeat's runs follow one another."""
    amat_args = amat_arguments() if amat else []
    runs: dict[str, list[dict[str, Any]]] = {k: [] for k in ("direct", "amat", "ping_pong", "ros",
                                                            "ros-processes")}
    for i in range(repeats):
        print(f"targets: repeat {i + 1}/{repeats} ...", file=sys.stderr, flush=True)
        runs["direct"].append(entry_sim_run("direct", []))
        if amat:
            runs["amat"].append(amat_run(amat, amat_args))
        runs["ping_pong"].append(ping_pong_run())
        runs["ros"].append(entry_sim_run("ros", [f"simulation.stop_altitude_m={ros_stop_m:g}"]))
        runs["ros-processes"].append(entry_sim_run("ros-processes", [f"simulation.dt_s={DT_S:g}"]))
    return runs


def _pairs(a: list[dict[str, Any]], b: list[dict[str, Any]], ka: str, kb: str) -> list[float]:
    """a[i][ka] / b[i][kb] for each repeat i where both ran."""
    return [x[ka] / y[kb] for x, y in zip(a, b, strict=False) if ka in x and kb in y and y[kb] > 0]


def _of(runs: list[dict[str, Any]], key: str) -> list[float]:
    return [float(r[key]) for r in runs if r.get(key) is not None]


def figures_of(runs: dict[str, list[dict[str, Any]]], ros_stop_m: float, amat_note: str) -> list[Figure]:
    """The issue's figures from the runs, in the issue's order."""
    half_pp = [{"two_exchange_per_s": r["round_trips_per_s"] / 2} for r in runs["ping_pong"]
               if "round_trips_per_s" in r]
    rows = [
        Figure("whole_process_vs_amat", f"whole process, `entry-sim run {MISSION}` / AMAT whole process",
               "x", "<=", 1.5, _pairs(runs["direct"], runs["amat"], "process_s", "process_s"), amat_note),
        Figure("stepping_vs_amat_propagation", "our stepping phase / AMAT's propagation", "x", "<=", 3.0,
               _pairs(runs["direct"], runs["amat"], "stepping_s", "propagation_s"), amat_note),
        Figure("ros_vs_ping_pong", "`ros` steps/s / two-exchange ping-pong ceiling "
               f"(half the in-process lean round-trip rate; ros to {ros_stop_m / 1e3:g} km)", "x", ">=", 0.7,
               _pairs(runs["ros"], half_pp, "steps_per_s", "two_exchange_per_s")),
        Figure("ros_processes_real_time",
               f"`ros-processes` faster than real time (stepping), dt {DT_S:g} s, whole entry", "x",
               ">=", 25.0,
               _of(runs["ros-processes"], "real_time_factor")),
        Figure("startup_direct", "start-up to step 0, direct", "s", "", None,
               _of(runs["direct"], "startup_s")),
        Figure("startup_ros", "start-up to step 0, ros", "s", "", None, _of(runs["ros"], "startup_s")),
        Figure("startup_ros_processes", "start-up to step 0, ros-processes", "s", "<=", 3.0,
               _of(runs["ros-processes"], "startup_s")),
    ]
    rss = [v for mode in ("direct", "ros", "ros-processes") for v in _of(runs[mode], "peak_rss_mb")]
    return [*rows, Figure("peak_rss", "peak RSS, any mode (one process; the largest of all runs)", "MB",
                          "<=", 300.0, rss, largest=True)]


# ---------------------------------------------------------------- printing


def _number(value: float, unit: str) -> str:
    text = f"{value:.3g}" if abs(value) < 100 else f"{value:.0f}"
    return f"{text} {unit}" if unit != "x" else f"{text}x"


def _row(figure: Figure) -> str:
    target = f"{figure.op} {_number(figure.threshold, figure.unit)}" if figure.threshold is not None else "-"
    value = figure.value
    if value is None:
        return f"| {figure.label} | not measured (every run failed: errors below) | {target} | - |"
    measured = (f"{_number(value, figure.unit)} ({_number(min(figure.values), figure.unit)}-"
                f"{_number(max(figure.values), figure.unit)})")
    if figure.threshold is None:
        return f"| {figure.label} | {measured} | - | - |"
    verdict = "met" if figure.met(value) else "**NOT met**"
    runs = f"{figure.runs_met}/{len(figure.values)} runs"
    return f"| {figure.label} | {measured} | {target} | {verdict} ({runs}) |"


def _median_text(runs: list[dict[str, Any]], key: str, fmt: str = ".2f") -> str:
    values = _of(runs, key)
    if not values:
        return "-"
    return f"{statistics.median(values):{fmt}} ({min(values):{fmt}}-{max(values):{fmt}})"


def print_details(runs: dict[str, list[dict[str, Any]]], ros_stop_m: float) -> None:
    """The measurements the figures come from: medians (range) of the repeats."""
    print("\n| run | steps | whole process s | start-up s | stepping s | steps/s | peak RSS MB |")
    print("|---|---|---|---|---|---|---|")
    for mode, label in (("direct", f"`entry-sim run {MISSION}` (direct), to the ground"),
                        ("ros", f"`--mode ros`, to {ros_stop_m / 1e3:g} km"),
                        ("ros-processes", f"`--mode ros-processes`, dt {DT_S:g} s, to the ground")):
        r = runs[mode]
        steps = _of(r, "steps")
        print(f"| {label} | {int(statistics.median(steps)) if steps else '-'} | "
              f"{_median_text(r, 'process_s')} | {_median_text(r, 'startup_s')} | "
              f"{_median_text(r, 'stepping_s')} | {_median_text(r, 'steps_per_s', '.0f')} | "
              f"{_median_text(r, 'peak_rss_mb', '.0f')} |")
    if runs["amat"]:
        a = runs["amat"]
        points = _of(a, "points")
        print(f"| AMAT 2.3.0 `bench/amat_entry.py`, same ballistic entry (start-up: AMAT's import and "
              f"set-up; stepping: its propagation) | {int(statistics.median(points)) if points else '-'} "
              f"points | {_median_text(a, 'process_s')} | {_median_text(a, 'import_setup_s')} | "
              f"{_median_text(a, 'propagation_s')} | - | - |")
    pp = runs["ping_pong"]
    print(f"| raw in-process ping-pong, lean nodes, {PING_PONG_ROUND_TRIPS} round trips (round trips/s) | "
          f"- | - | - | - | {_median_text(pp, 'round_trips_per_s', '.0f')} | - |")
    rp = [r["steps"] * DT_S / r["process_s"] for r in runs["ros-processes"] if "process_s" in r]
    if rp:
        print(f"\n`ros-processes` real-time factor counting the whole process (flight time / process wall "
              f"time, start-up and shutdown included): {statistics.median(rp):.2f}x "
              f"({min(rp):.2f}-{max(rp):.2f}x)")


def print_table(figures: list[Figure], repeats: int, header: str) -> None:
    print(header)
    print(f"\n| figure | value: median (range) of {repeats} | target | met |")
    print("|---|---|---|---|")
    for figure in figures:
        if not figure.skipped:
            print(_row(figure))
    targets = [f for f in figures if f.threshold is not None and not f.skipped]
    print(f"\n{sum(bool(f.met(f.value)) for f in targets)} of {len(targets)} targets met")
    skipped = [f for f in figures if f.skipped]
    if skipped:
        print(f"AMAT rows left out ({'; '.join(f.label for f in skipped)}): {skipped[0].note}")


def print_errors(runs: dict[str, list[dict[str, Any]]]) -> None:
    for name, each in runs.items():
        for i, run in enumerate(each):
            if "error" in run:
                print(f"error: {name}, repeat {i + 1}: {run['error']}")


# ---------------------------------------------------------------- main


def _machine() -> dict[str, Any]:
    return {"cores": os.cpu_count(), "python": sys.version.split()[0], "platform": platform.platform(),
            "load_average": list(os.getloadavg())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=REPEATS, help="runs per measurement (median, range)")
    parser.add_argument("--ros-stop-altitude-m", type=float, default=ROS_STOP_M,
                        help="stop altitude of the `ros` steps/s runs (default 60 km)")
    parser.add_argument("--json", type=Path, default=DEFAULT_JSON, help="where to write the figures")
    parser.add_argument("--ping-pong-child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.ping_pong_child:
        _ping_pong_child()
        return

    started = datetime.datetime.now().astimezone()
    before = _machine()
    amat = amat_python()
    amat_note = "" if amat else ("skipped: AMAT is not installed (make bench installs it into .venv-amat; "
                                 "offline that fails)")
    start = time.perf_counter()
    runs = measure(args.repeats, args.ros_stop_altitude_m, amat)
    elapsed = time.perf_counter() - start
    figures = figures_of(runs, args.ros_stop_altitude_m, amat_note)
    after = _machine()
    header = (f"issue 12 targets, {started:%Y-%m-%d %H:%M %Z}, {before['cores']} cores, Python "
              f"{before['python']}; load average {before['load_average'][0]:.1f} before, "
              f"{after['load_average'][0]:.1f} after; {elapsed:.0f} s")
    print_table(figures, args.repeats, header)
    print_details(runs, args.ros_stop_altitude_m)
    print_errors(runs)
    print("\n(a figure is met when its median is, the peak RSS when the largest run's is; `k/n runs`: "
          "the runs that met it. Each ratio is taken per repeat, its two sides measured one after the "
          "other; the `ros` ceiling is half of that repeat's ping-pong rate.)")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({
        "date": started.isoformat(), "machine": before, "load_average_after": after["load_average"],
        "elapsed_s": elapsed, "repeats": args.repeats, "mission": MISSION,
        "ros_stop_altitude_m": args.ros_stop_altitude_m, "amat": amat_note or "AMAT 2.3.0",
        "figures": [f.as_json() for f in figures], "runs": runs,
    }, indent=2) + "\n")
    print(f"figures: {args.json}")


if __name__ == "__main__":
    main()
