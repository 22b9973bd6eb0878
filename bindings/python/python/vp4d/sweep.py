"""Sweeps: every combination of scenarios, planners and settings planned in
worker processes, one result row per task, written as tasks finish.

    python -m vp4d.sweep SPEC.yaml --out results.parquet [--engine local|ray] [--address ADDR]
                         [--workers N] [--resume] [--memory-budget BYTES]

The spec (YAML)::

    scenarios:                # paths or globs, from the spec's folder ($VARS and ~ expanded)
      - examples/scenarios/split.yaml
      - path: "$VP4D_CORPUS/*/seq.yaml"
        starts: all           # this entry's own starts (and planners, if given)
    starts: [0, 1]            # all: every configuration of the starts.csv beside the
                              # scenario; a list of them; absent: the file's own starts
    planners: [sequential, view_search]
    settings:                 # each key a list; the sweep runs their grid
      render_scale: [0.05, 0.1]
      iterations: [1]

Each task plans one scenario at one start configuration with one planner
and one combination of the settings (the keyword arguments of :func:`vp4d.plan`: ``render_scale``,
``iterations``, ``time_budget``, ``stationary_bonus``, ``focal_weight``,
``coordinated_nodes``, ``motion``) on the CPU renderer, so that a row is
the plan ``vp4d plan FILE --planner P ...`` makes, bit for bit, whatever
the worker. A task that fails (a bad file, a refusal over the memory
budget) is a row with ``ok`` False and vp4d's message, never a crash of the
sweep; a worker process that dies fails only the tasks it was running.

With ``simulate``, each task simulates instead (:func:`vp4d.simulate`,
``vp4d simulate``) and the grid grows by its lists::

    simulate:
      mode: [offline, receding]        # default [receding]
      predictor: [observed, script]    # receding only (offline runs once); default [script]
      deviation: [0, 0.5, 1, 2]        # metres; default [0]
      seeds: [0, 1, 2, 3, 4]           # default [0]
      budget_ms: [.inf]                # per tick; .inf or null: no limit (default 100)
      horizon: [10]                    # also keep_out_sigmas, keep_out_cap, safety_filter

A row is then ``vp4d simulate FILE --planner P --mode M --predictor X
--deviation D --seed S ...``; with no tick budget, bit for bit. Its
columns add ``predictor`` and the simulation's figures
(:data:`SIMULATION_COLUMNS`) to the plan sweep's.

Rows go to a CSV beside the output as each task finishes (so an interrupted
sweep keeps what it did) and to the Parquet file (pyarrow) as well;
``--resume`` keeps the rows already written, runs the rest and first
prints ``N done, M to run``. The engine is local worker processes (one per
core by default), or a Ray cluster (``--engine ray``: one Ray task per
row, retried when its worker dies).

Needs PyYAML for the spec and pyarrow for Parquet
(``pip install pyyaml pyarrow``); a CSV output needs neither pyarrow nor,
for a spec given as a dict to :func:`run`, PyYAML.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import glob
import itertools
import json
import math
import multiprocessing
import os
import pathlib
import socket
import statistics
import sys
import time
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union, cast

#: The settings a spec may sweep: keyword arguments of :func:`vp4d.plan`.
SETTINGS = ("render_scale", "iterations", "time_budget", "stationary_bonus", "focal_weight", "coordinated_nodes", "motion")

#: The result columns before and after the settings' (one per swept setting, by name).
KEY_COLUMNS = ("scenario", "planner", "start")
RESULT_COLUMNS = (
    "mode",
    "deviation",
    "seed",
    "mean_view_reward",
    "mean_view_reward_per_drone",
    "realized_mean_view_reward",
    "collisions",
    "actor_safety_violations",
    "wall_seconds",
    "worker",
    "ok",
    "error",
    "key",
)

SPEC_KEYS = ("scenarios", "starts", "planners", "settings", "simulate")

#: The lists a spec's ``simulate`` may give: :func:`vp4d.simulate`'s
#: keyword arguments (``seeds``: its ``seed``).
SIMULATE_KEYS = (
    "mode",
    "predictor",
    "deviation",
    "seeds",
    "budget_ms",
    "horizon",
    "keep_out_sigmas",
    "keep_out_cap",
    "safety_filter",
)

#: Columns a simulation sweep adds: the predictor after ``seed``, and these
#: figures of ``vp4d simulate --json`` before ``wall_seconds``.
SIMULATION_COLUMNS = (
    "realized_mean_view_reward_per_drone",
    "planned_mean_view_reward",
    "actor_safety_violations_at_steps",
    "drone_separation_violations",
    "safety_filtered_segments",
    "budget_exhausted_ticks",
    "failed_ticks",
    "tick_ms_p50",
    "tick_ms_p99",
)

#: The columns that hang on the machine and the moment (times, the worker),
#: not on the task: rows of two runs of a sweep agree in every other column.
VARYING_COLUMNS = ("wall_seconds", "worker", "tick_ms_p50", "tick_ms_p99")

#: The simulate lists a task row carries as columns of their own (beside
#: mode, deviation, seed and predictor), when the spec gives them.
_SIMULATE_SETTINGS = ("budget_ms", "horizon", "keep_out_sigmas", "keep_out_cap", "safety_filter")


class SpecError(ValueError):
    """A sweep spec that cannot run; the message names the key and the value."""


Task = Dict[str, Any]


def load_spec(spec: Union[str, "os.PathLike[str]", Mapping[str, Any]]) -> Tuple[Dict[str, Any], pathlib.Path]:
    """The spec as a dict and the folder its relative paths start from: a
    YAML file's, or the working folder for a dict."""
    if isinstance(spec, Mapping):
        return dict(spec), pathlib.Path.cwd()
    path = pathlib.Path(os.fspath(spec))
    try:
        import yaml
    except ImportError as e:  # pragma: no cover - an install without PyYAML
        raise SpecError("reading a YAML spec needs PyYAML: pip install pyyaml") from e
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise SpecError(f"{path}: {e.strerror}") from e
    except yaml.YAMLError as e:
        raise SpecError(f"{path}: not YAML: {e}") from e
    if not isinstance(data, dict):
        raise SpecError(f"{path}: expected a mapping with scenarios, planners and settings")
    return data, path.resolve().parent


def _list(spec: Mapping[str, Any], key: str, where: str = "") -> List[Any]:
    value = spec.get(key)
    if isinstance(value, (str, int, float)):
        return [value]
    if not isinstance(value, list) or not value:
        raise SpecError(f"{where}{key} = {value!r}: expected a non-empty list")
    return value


def _starts_of(value: Any, where: str) -> Union[None, str, List[int]]:
    if value is None or value == "all":
        return cast(Optional[str], value)
    values = value if isinstance(value, list) else [value]
    if not values or any(isinstance(k, bool) or not isinstance(k, int) or k < 0 for k in values):
        raise SpecError(f"{where} = {value!r}: expected all, a list of start configurations (0, 1, ...) or nothing")
    return list(values)


def _starts_csv(scenario: str) -> pathlib.Path:
    return pathlib.Path(scenario).with_name("starts.csv")


def _planners(value: Any, where: str) -> List[str]:
    from ._plan import PLANNERS

    out = []
    for p in value if isinstance(value, list) else [value]:
        name = str(p).replace("-", "_")
        if name not in PLANNERS:
            raise SpecError(f"{where}: {p!r} is not a planner (expected one of {', '.join(PLANNERS)})")
        out.append(name)
    if not out:
        raise SpecError(f"{where} = {value!r}: expected a non-empty list")
    return out


Scenario = Tuple[str, Union[None, str, List[int]], List[str]]


def _scenarios(spec: Mapping[str, Any], base: pathlib.Path) -> List[Scenario]:
    """Every scenario file of the spec with the starts it runs at and its planners."""
    default_starts = _starts_of(spec.get("starts"), "starts")
    default_planners = _planners(spec.get("planners"), "planners") if "planners" in spec else None
    out: List[Scenario] = []
    for i, entry in enumerate(_list(spec, "scenarios")):
        starts, planners = default_starts, default_planners
        if isinstance(entry, dict):
            extra = [k for k in entry if k not in ("path", "starts", "planners")]
            if extra or "path" not in entry:
                raise SpecError(f"scenarios[{i}] = {entry!r}: expected a path, or a mapping of path, starts and planners")
            pattern = entry["path"]
            if "starts" in entry:
                starts = _starts_of(entry["starts"], f"scenarios[{i}].starts")
            if "planners" in entry:
                planners = _planners(entry["planners"], f"scenarios[{i}].planners")
        else:
            pattern = entry
        if planners is None:
            raise SpecError(f"scenarios[{i}]: no planners (give `planners` in the spec or the entry)")
        if not isinstance(pattern, str):
            raise SpecError(f"scenarios[{i}] = {pattern!r}: not a path")
        expanded = os.path.expanduser(os.path.expandvars(pattern))
        full = expanded if os.path.isabs(expanded) else str(base / expanded)
        found = sorted(glob.glob(full)) if any(c in expanded for c in "*?[") else [full]
        if not found:
            raise SpecError(f"scenarios[{i}] = {pattern!r}: matches no file")
        out.extend((f, starts, planners) for f in found)
    return out


def _start_indices(scenario: str, starts: Union[None, str, List[int]]) -> List[Optional[int]]:
    """The start configurations a scenario runs at (None: the file's own)."""
    if starts is None:
        return [None]
    if not isinstance(starts, str):
        return list(starts)  # a k the file lacks is that task's failed row
    import vp4d

    csv_path = _starts_csv(scenario)
    if not csv_path.is_file():
        raise SpecError(f"starts: all, but {scenario} has no starts.csv beside it")
    try:
        with vp4d.World.load(scenario) as world:
            return list(range(world.start_configurations(csv_path)))
    except vp4d.Error as e:
        raise SpecError(f"starts: all: {e}") from e


def tasks(spec: Mapping[str, Any], base: pathlib.Path) -> List[Task]:
    """Every task of the spec, in a fixed order: scenario, start, planner,
    then the settings' grid in the spec's key order."""
    unknown = [k for k in spec if k not in SPEC_KEYS]
    if unknown:
        raise SpecError(f"{unknown[0]}: not a spec key (expected {', '.join(SPEC_KEYS)})")
    runs = _simulations(spec["simulate"]) if spec.get("simulate") is not None else [{}]
    scenarios = _scenarios(spec, base)
    settings = spec.get("settings") or {}
    if not isinstance(settings, dict):
        raise SpecError(f"settings = {settings!r}: expected a mapping of lists")
    for k, v in settings.items():
        if k not in SETTINGS:
            raise SpecError(f"settings.{k}: not a setting (expected {', '.join(SETTINGS)})")
        if not isinstance(v, list) or not v:
            raise SpecError(f"settings.{k} = {v!r}: expected a non-empty list")
    names = list(settings)
    out = []
    for scenario, starts, planners in scenarios:
        for start, planner in itertools.product(_start_indices(scenario, starts), planners):
            for values, sim in itertools.product(itertools.product(*(settings[k] for k in names)), runs):
                task: Task = {"scenario": scenario, "planner": planner, "start": start}
                task.update(zip(names, values))
                task.update(sim)
                task["key"] = json.dumps(task, sort_keys=True)
                out.append(task)
    return out


def _simulations(value: Any) -> List[Task]:
    """The simulations of a spec's ``simulate``, in order: each deviation,
    seed and the other lists' grid, then offline and each receding
    predictor (an offline run does not depend on the predictor)."""
    if not isinstance(value, dict):
        raise SpecError(f"simulate = {value!r}: expected a mapping of lists ({', '.join(SIMULATE_KEYS)})")
    for k in value:
        if k not in SIMULATE_KEYS:
            raise SpecError(f"simulate.{k}: not a simulation key (expected {', '.join(SIMULATE_KEYS)})")
    lists = {k: _list(value, k, "simulate.") if k in value else None for k in SIMULATE_KEYS}
    from ._simulate import SIMULATION_MODES, SIMULATION_PREDICTORS

    modes = lists["mode"] or ["receding"]
    predictors = lists["predictor"] or ["script"]
    for m in modes:
        if m not in SIMULATION_MODES:
            raise SpecError(f"simulate.mode: {m!r} is not a mode (expected {', '.join(SIMULATION_MODES)})")
    for p in predictors:
        if p not in SIMULATION_PREDICTORS:
            raise SpecError(f"simulate.predictor: {p!r} is not a predictor (expected {', '.join(SIMULATION_PREDICTORS)})")
    runs: List[Tuple[str, Optional[str]]] = []
    for m in modes:
        runs.extend([("offline", None)] if m == "offline" else [("receding", p) for p in predictors])
    numbers = {"deviation": lists["deviation"] or [0.0], "seed": lists["seeds"] or [0]}
    for k, vs in numbers.items():
        for v in vs:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or (k == "seed" and not isinstance(v, int)):
                raise SpecError(f"simulate.{'seeds' if k == 'seed' else k}: {v!r} is not a number")
    extra = [k for k in _SIMULATE_SETTINGS if lists[k] is not None]
    out: List[Task] = []
    grid: Iterable[Tuple[Any, ...]] = itertools.product(numbers["deviation"], numbers["seed"], *(lists[k] for k in extra))
    for deviation, seed, *values in grid:
        for mode, predictor in runs:
            sim: Task = {"mode": mode, "deviation": float(deviation), "seed": seed, "predictor": predictor}
            sim.update((k, _budget(v) if k == "budget_ms" else v) for k, v in zip(extra, values))
            out.append(sim)
    return out


def _budget(v: Any) -> Optional[float]:
    """A tick budget of the spec: milliseconds, or None for no limit
    (YAML's ``.inf``, the text ``inf`` or null)."""
    if v is None or (isinstance(v, str) and v.lower() in ("inf", ".inf")) or v == math.inf:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
        raise SpecError(f"simulate.budget_ms: {v!r} is not a number of milliseconds > 0, .inf or null")
    return float(v)


# One world per scenario file per worker process: worlds are immutable and
# loading a glTF scene costs more than a coarse plan.
_WORLDS: Dict[str, Any] = {}


def run_task(task: Task, memory_budget: Optional[int] = None, threads: Optional[int] = None) -> Dict[str, Any]:
    """Plans one task in this process; its row. Never raises for a failing
    task: the row has ``ok`` False and the error. ``threads`` sizes the
    process's pool of planning threads (``RAYON_NUM_THREADS``, unless the
    environment sets it) before its first task: the sweep's workers share
    the machine's cores instead of each starting a thread per core. The
    rows do not depend on it (vp4d plans the same whatever the thread
    count)."""
    if threads is not None:
        os.environ.setdefault("RAYON_NUM_THREADS", str(threads))
    import vp4d

    started = time.perf_counter()
    row: Dict[str, Any] = {k: v for k, v in task.items() if not k.startswith("_")}
    row.update({c: None for c in RESULT_COLUMNS if c not in task and c != "key"})
    if "mode" in task:
        row.update({c: None for c in SIMULATION_COLUMNS})
    else:
        row["mode"] = "plan"
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    try:
        if memory_budget is not None:
            vp4d.set_memory_budget(memory_budget)
        world = _WORLDS.get(task["scenario"])
        if world is None:
            world = _WORLDS[task["scenario"]] = vp4d.World.load(task["scenario"])
        moved = None if task.get("start") is None else world.with_starts(_starts_csv(task["scenario"]), task["start"])
        options = {k: task[k] for k in SETTINGS if k in task}
        try:
            if "mode" in task:
                row.update(_simulate_row(moved or world, task, options))
            else:
                with vp4d.plan(moved or world, planner=task["planner"], backend="cpu", **options) as plan:
                    s = plan.summary
                    row.update(
                        mean_view_reward=s.mean_view_reward,
                        mean_view_reward_per_drone=s.mean_view_reward_per_drone,
                        collisions=s.collisions,
                    )
            row.update(ok=True, error="")
        finally:
            if moved is not None:
                moved.close()
    except vp4d.Error as e:
        row.update(ok=False, error=str(e))
    except Exception as e:  # noqa: BLE001 - any failure of one task is its row, not the sweep's end
        row.update(ok=False, error=f"{type(e).__name__}: {e}")
    row["wall_seconds"] = time.perf_counter() - started
    return row


def _simulate_row(world: Any, task: Task, options: Dict[str, Any]) -> Dict[str, Any]:
    """The figures of one simulation task (:func:`vp4d.simulate` on the CPU
    renderer)."""
    import vp4d

    sim_options = {k: task[k] for k in _SIMULATE_SETTINGS if k in task}
    with vp4d.simulate(
        world,
        task["mode"],
        deviation=task["deviation"],
        seed=task["seed"],
        predictor=task["predictor"] or "script",
        planner=task["planner"],
        backend="cpu",
        **sim_options,
        **options,
    ) as sim:
        i = sim.info
        return {
            "mean_view_reward": i.planned_mean_view_reward,
            "mean_view_reward_per_drone": None
            if i.planned_mean_view_reward is None
            else i.planned_mean_view_reward / max(i.drones, 1),
            "realized_mean_view_reward": i.realized_mean_view_reward,
            "collisions": i.collisions,
            "actor_safety_violations": i.actor_safety_violations,
            **{c: getattr(i, c) for c in SIMULATION_COLUMNS},
        }


def columns(task_list: Sequence[Task]) -> List[str]:
    """The result columns: the keys, the swept settings (in the spec's
    order), then the results."""
    settings: List[str] = []
    for t in task_list:
        settings.extend(k for k in t if k in (*SETTINGS, *_SIMULATE_SETTINGS) and k not in settings)
    results = list(RESULT_COLUMNS)
    if any("mode" in t for t in task_list):
        results.insert(results.index("seed") + 1, "predictor")
        at = results.index("wall_seconds")
        results[at:at] = SIMULATION_COLUMNS
    return [*KEY_COLUMNS, *settings, *results]


def _csv_path(out: pathlib.Path) -> pathlib.Path:
    return out if out.suffix.lower() == ".csv" else out.with_suffix(".csv")


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)  # the shortest text that reads back as the same double
    return str(v)


def read_rows(out: pathlib.Path) -> List[Dict[str, Any]]:
    """The rows an earlier run wrote (from the CSV beside ``out``), with
    numbers and flags back in their types."""
    path = _csv_path(out)
    if not path.is_file():
        return []
    rows = []
    with path.open(newline="", encoding="utf-8") as f:
        for r in csv.DictReader(f):
            rows.append({k: _parse(k, v) for k, v in r.items()})
    return rows


def _parse(column: str, text: str) -> Any:
    if text == "" and column not in ("error",):
        return None
    if column in ("scenario", "planner", "mode", "predictor", "worker", "error", "key", "motion"):
        return text
    if column in ("ok", "safety_filter"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        return float(text)


#: The most seconds between two rewrites of a sweep's Parquet file.
PARQUET_EVERY = 2.0


class _Writer:
    """Appends rows to the CSV as they come, and rewrites the Parquet file
    (Parquet cannot be appended to) at most every :data:`PARQUET_EVERY`
    seconds and at the end, so that a long sweep does not spend its time
    rewriting its results."""

    def __init__(self, out: pathlib.Path, cols: List[str], kept: List[Dict[str, Any]]) -> None:
        self.out, self.cols, self.rows = out, cols, list(kept)
        self.csv = _csv_path(out)
        self.parquet = out if out.suffix.lower() == ".parquet" else None
        if self.parquet is not None:
            try:
                import pyarrow  # noqa: F401
            except ImportError as e:  # pragma: no cover - an install without pyarrow
                raise SpecError("a .parquet output needs pyarrow: pip install pyarrow (or write a .csv)") from e
        self.out.parent.mkdir(parents=True, exist_ok=True)
        with self.csv.open("w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(cols)
            for r in self.rows:
                w.writerow([_cell(r.get(c)) for c in cols])
        self._write_parquet()

    def add(self, row: Dict[str, Any]) -> None:
        self.rows.append(row)
        with self.csv.open("a", newline="", encoding="utf-8") as f:
            csv.writer(f).writerow([_cell(row.get(c)) for c in self.cols])
        if time.monotonic() - self.written >= PARQUET_EVERY:
            self._write_parquet()

    def close(self) -> None:
        """Writes the Parquet file with every row."""
        self._write_parquet()

    def _write_parquet(self) -> None:
        self.written = time.monotonic()
        if self.parquet is None:
            return
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.table({c: [r.get(c) for r in self.rows] for c in self.cols})
        tmp = self.parquet.with_name(self.parquet.name + ".part")
        pq.write_table(table, tmp)
        os.replace(tmp, self.parquet)


class _Progress:
    """Tasks done, running, failed and the time left, on one terminal line."""

    def __init__(self, total: int, stream: Any, enabled: bool) -> None:
        self.total, self.stream, self.enabled = total, stream, enabled
        self.done = self.failed = 0
        self.started = time.monotonic()

    def show(self, running: int) -> None:
        if not self.enabled:
            return
        elapsed = time.monotonic() - self.started
        eta = elapsed / self.done * (self.total - self.done) if self.done else float("nan")
        eta_text = "?" if math.isnan(eta) else f"{eta:.0f} s"
        end = "\n" if self.done == self.total else ""
        self.stream.write(
            f"\r{self.done}/{self.total} done, {running} running, {self.failed} failed, ETA {eta_text}   {end}"
        )
        self.stream.flush()


def _failed_row(task: Task, error: str) -> Dict[str, Any]:
    """The row of a task that no worker finished."""
    row = {k: v for k, v in task.items() if not k.startswith("_")}
    row.setdefault("mode", "plan")
    row.update(ok=False, error=error)
    return row


def _local(todo: List[Task], workers: int, memory_budget: Optional[int]) -> Iterable[Tuple[int, Dict[str, Any]]]:
    """Runs the tasks on local worker processes; yields (running, row) as
    each finishes. A worker that dies fails the tasks it had; the pool is
    made again for the rest."""
    pending = list(todo)
    context = multiprocessing.get_context("spawn")
    while pending:
        with cf.ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            # The cores shared out among the workers, at least one each.
            threads = max(1, (os.cpu_count() or 1) // workers)
            futures = {pool.submit(run_task, t, memory_budget, threads): t for t in pending}
            pending = []
            for fut in cf.as_completed(futures):
                task = futures[fut]
                try:
                    row = fut.result()
                except cf.process.BrokenProcessPool:
                    # A dead worker breaks the pool for every task not yet
                    # finished: each runs once more on a new pool, and one
                    # that breaks it again is a failed row.
                    if not task.get("_retried"):
                        pending.append({**task, "_retried": True})
                        continue
                    row = _failed_row(task, "the worker process died running it, twice")
                yield sum(1 for f in futures if not f.done()), row


#: How often Ray runs a task again when its worker process dies.
RAY_RETRIES = 3


def _ray(
    todo: List[Task], workers: int, memory_budget: Optional[int], address: Optional[str]
) -> Iterable[Tuple[int, Dict[str, Any]]]:
    """Runs the tasks on a Ray cluster, one Ray task each (retried when its
    worker dies): at ``address``, else ``RAY_ADDRESS``, else a local Ray
    started for the run with ``workers`` CPUs (and stopped after it)."""
    try:
        import ray
    except ImportError as e:
        raise SpecError("engine = 'ray' needs Ray: pip install 'ray>=2.9'") from e
    started_here = False
    if not ray.is_initialized():
        target = address or os.environ.get("RAY_ADDRESS")
        if target:
            ray.init(address=target, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
            started_here = True
    try:
        remote = ray.remote(num_cpus=1, max_retries=RAY_RETRIES)(run_task)
        # One CPU per task, so one planning thread.
        refs = {remote.remote(t, memory_budget, 1): t for t in todo}
        cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                try:
                    row = ray.get(ref)
                except ray.exceptions.RayError as e:
                    # Its worker died more often than the retries, or Ray lost it.
                    row = _failed_row(refs[ref], f"ray: {type(e).__name__}: {e}")
                yield min(len(pending), cpus), row
    finally:
        if started_here:
            ray.shutdown()


def run(
    spec: Union[str, "os.PathLike[str]", Mapping[str, Any]],
    *,
    out: Union[str, "os.PathLike[str]"],
    engine: str = "local",
    address: Optional[str] = None,
    workers: Optional[int] = None,
    resume: bool = False,
    memory_budget: Optional[int] = None,
    progress: Optional[bool] = None,
    stream: Any = None,
) -> List[Dict[str, Any]]:
    """Runs the sweep ``spec`` (a YAML path or a dict) and writes its rows
    to ``out`` (``.parquet``, with a CSV beside it, or ``.csv``); returns
    every row, in the spec's task order.

    ``engine`` is ``local`` (worker processes here; ``workers``, default
    one per core) or ``ray`` (one Ray task per row, run again up to
    :data:`RAY_RETRIES` times when its worker dies, on the cluster at
    ``address``, else ``RAY_ADDRESS``, else a local Ray started for the run
    with ``workers`` CPUs). ``resume`` keeps the rows ``out`` already has and runs
    only the other tasks. ``memory_budget`` (bytes) is set in every worker
    (:func:`vp4d.set_memory_budget`). ``progress`` (default: when
    ``stream`` is a terminal) shows tasks done, running, failed and the
    time left on ``stream`` (default standard error)."""
    if engine not in ("local", "ray"):
        raise SpecError(f"engine = {engine!r}: expected local (worker processes) or ray")
    stream = sys.stderr if stream is None else stream
    data, base = load_spec(spec)
    task_list = tasks(data, base)
    cols = columns(task_list)
    out_path = pathlib.Path(os.fspath(out))
    if out_path.suffix.lower() not in (".parquet", ".csv"):
        raise SpecError(f"out = {str(out)!r}: expected a .parquet or .csv file")
    keys = {t["key"] for t in task_list}
    kept = [r for r in read_rows(out_path) if r.get("key") in keys] if resume else []
    done = {r["key"] for r in kept}
    todo = [t for t in task_list if t["key"] not in done]
    if resume:
        stream.write(f"{len(done)} done, {len(todo)} to run\n")
        stream.flush()
    writer = _Writer(out_path, cols, kept)
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise SpecError(f"workers = {n}: expected at least 1")
    bar = _Progress(len(todo), stream, stream.isatty() if progress is None else progress)
    bar.show(min(n, len(todo)))
    results = _local(todo, n, memory_budget) if engine == "local" else _ray(todo, n, memory_budget, address)
    try:
        for running, row in results:
            writer.add(row)
            bar.done += 1
            bar.failed += 0 if row.get("ok") else 1
            bar.show(running)
    finally:
        # Interrupted too: the Parquet file holds every row the CSV has.
        writer.close()
    order = {t["key"]: i for i, t in enumerate(task_list)}
    return sorted(writer.rows, key=lambda r: order.get(r.get("key"), len(order)))


def summary(rows: Sequence[Mapping[str, Any]]) -> str:
    """A table per scenario and planner: tasks, failures, and the mean view
    reward's mean and spread (population standard deviation, as `vp4d
    reproduce` gives it) over the starts and settings, in all and per drone
    (Table 3.2's figure). Simulations get a row per scenario, planner,
    deviation, mode and predictor instead: the realized mean view reward's
    mean and spread over the seeds, and the collisions and actor safety
    violations summed. Groups come in the order of their first row (the
    spec's, for :func:`run`'s rows)."""

    def stats(rs: List[Mapping[str, Any]], column: str) -> Tuple[str, str]:
        values = [float(r[column]) for r in rs if r.get("ok") and r.get(column) is not None]
        if not values:
            return "-", "-"
        return f"{statistics.fmean(values):.1f}", f"{statistics.pstdev(values):.1f}"

    def total(rs: List[Mapping[str, Any]], column: str) -> int:
        return sum(int(r[column]) for r in rs if r.get("ok") and r.get(column) is not None)

    simulated = [r for r in rows if r.get("mode") not in (None, "plan")]
    planned = [r for r in rows if r.get("mode") in (None, "plan")]
    lines = []
    if planned:
        groups: Dict[Tuple[str, str], List[Mapping[str, Any]]] = {}
        for r in planned:
            groups.setdefault((str(r.get("scenario")), str(r.get("planner"))), []).append(r)
        lines += [
            "| scenario | planner | tasks | failed | mean view reward | sd | per drone | sd |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for (scenario, planner), rs in groups.items():
            failed = sum(1 for r in rs if not r.get("ok"))
            mean, sd = stats(rs, "mean_view_reward")
            per, per_sd = stats(rs, "mean_view_reward_per_drone")
            lines.append(
                f"| {os.path.relpath(scenario)} | {planner} | {len(rs)} | {failed} | {mean} | {sd} | {per} | {per_sd} |"
            )
    if simulated:
        runs: Dict[Tuple[str, str, float, str], List[Mapping[str, Any]]] = {}
        for r in simulated:
            run = str(r.get("mode")) if r.get("mode") == "offline" else f"{r.get('mode')} ({r.get('predictor')})"
            key = (str(r.get("scenario")), str(r.get("planner")), float(r.get("deviation") or 0.0), run)
            runs.setdefault(key, []).append(r)
        if lines:
            lines.append("")
        lines += [
            "| scenario | planner | deviation (m) | run | tasks | failed | realized mean view reward | sd "
            "| collisions | actor safety violations |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for (scenario, planner, deviation, run), rs in runs.items():
            failed = sum(1 for r in rs if not r.get("ok"))
            mean, sd = stats(rs, "realized_mean_view_reward")
            lines.append(
                f"| {os.path.relpath(scenario)} | {planner} | {deviation:g} | {run} | {len(rs)} | {failed} "
                f"| {mean} | {sd} | {total(rs, 'collisions')} | {total(rs, 'actor_safety_violations')} |"
            )
    return "\n".join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m vp4d.sweep``: exit code 0 when every task ran, 1 when some
    failed (their rows say why), 2 for a spec or an option that cannot run."""
    p = argparse.ArgumentParser(prog="python -m vp4d.sweep", description="Plan or simulate every combination of a sweep spec.")
    p.add_argument("spec", help="the sweep spec (YAML)")
    p.add_argument("--out", required=True, help="results: .parquet (with a .csv beside it) or .csv")
    p.add_argument(
        "--engine", default="local", choices=["local", "ray"], help="local: worker processes here; ray: a Ray cluster"
    )
    p.add_argument("--address", default=None, help="ray: the cluster (default: RAY_ADDRESS, else a local Ray)")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    p.add_argument("--resume", action="store_true", help="keep the rows already in --out, run the rest")
    p.add_argument("--memory-budget", type=int, default=None, help="bytes each worker may use (vp4d's budget)")
    a = p.parse_args(argv)
    try:
        rows = run(
            a.spec,
            out=a.out,
            engine=a.engine,
            address=a.address,
            workers=a.workers,
            resume=a.resume,
            memory_budget=a.memory_budget,
        )
    except SpecError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(summary(rows))
    return 0 if all(r.get("ok") for r in rows) else 1


if __name__ == "__main__":
    # Through the package's module, so that the workers unpickle
    # `vp4d.sweep.run_task`, not this `__main__`'s copy.
    from vp4d.sweep import main as _main

    sys.exit(_main())
