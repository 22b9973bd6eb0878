"""``vp4d.sweep`` on local worker processes: every row is the plan ``vp4d
plan`` makes for its scenario, start, planner and settings, bit for bit,
with one worker or two, and every simulation row is ``vp4d simulate``'s;
``resume`` plans only what is missing; a failing task is a row, never the
sweep's end; bad specs are refused naming the key."""

import io
import json
import subprocess
import sys

import pyarrow.parquet as pq
import pytest
import vp4d
from vp4d import sweep

VARYING = sweep.VARYING_COLUMNS


@pytest.fixture(scope="module")
def spec(corpus):
    from conftest import ROOT

    return {
        "scenarios": [
            str(ROOT / "examples/scenarios/tiny.json"),
            {"path": str(corpus / "split/seq.yaml"), "starts": [0, 3]},
        ],
        "planners": ["sequential", "view-search"],
        "settings": {"render_scale": [0.05]},
    }


def same(rows):
    return [{k: v for k, v in r.items() if k not in VARYING} for r in rows]


def cli_plan(cli, tmp_path, row):
    out = tmp_path / "plan.json"
    args = ["plan", row["scenario"], "--planner", row["planner"].replace("_", "-"), "--render-scale", row["render_scale"]]
    if row["start"] is not None:
        args += ["--starts", str(sweep._starts_csv(row["scenario"])), "--start-index", row["start"]]
    cli.run(*args, "--json", out)
    return json.loads(out.read_text())


def test_rows_are_the_cli_plans_bit_for_bit_with_one_worker_or_two(cli, tmp_path, spec):
    two = sweep.run(spec, out=tmp_path / "two.parquet", workers=2)
    assert len(two) == 2 * 1 + 2 * 2 and all(r["ok"] for r in two), two
    assert [(r["planner"], r["start"]) for r in two[:2]] == [("sequential", None), ("view_search", None)]
    for r in two:
        theirs = cli_plan(cli, tmp_path, r)
        assert r["mean_view_reward"] == theirs["mean_view_reward"], r
        assert r["mean_view_reward_per_drone"] == theirs["mean_view_reward_per_drone"]
        assert r["collisions"] == theirs["collisions"] and r["mode"] == "plan"
    # The starts moved the drones: the two configurations plan differently.
    split = [r["mean_view_reward"] for r in two if r["start"] is not None and r["planner"] == "sequential"]
    assert split[0] != split[1]
    one = sweep.run(spec, out=tmp_path / "one.csv", workers=1)
    assert same(one) == same(two)
    assert len({r["worker"] for r in two}) == 2, "two worker processes shared the tasks"
    # The Parquet file holds what the CSV beside it holds, in the same columns.
    table = pq.read_table(tmp_path / "two.parquet").to_pylist()
    assert sorted(same(table), key=lambda r: r["key"]) == sorted(same(sweep.read_rows(tmp_path / "two.csv")), key=lambda r: r["key"])
    assert list(table[0]) == sweep.columns(sweep.tasks(spec, tmp_path))


def test_resume_keeps_the_rows_written_and_plans_only_the_rest(tmp_path, spec):
    out = tmp_path / "r.parquet"
    first = sweep.run(spec, out=out, workers=2)
    # An interrupted run: the CSV has its header and two rows.
    lines = (tmp_path / "r.csv").read_text().splitlines(keepends=True)
    (tmp_path / "r.csv").write_text("".join(lines[:3]))
    log = io.StringIO()
    again = sweep.run(spec, out=out, workers=2, resume=True, stream=log)
    assert log.getvalue().splitlines()[0] == "2 done, 4 to run"
    kept = {r["key"]: r for r in sweep.read_rows(tmp_path / "r.csv")[:2]}
    for r in again:
        if r["key"] in kept:
            assert r == kept[r["key"]], "a kept row is the one written before, its worker and time too"
    assert same(again) == same(first)
    # Nothing left: nothing runs.
    log = io.StringIO()
    sweep.run(spec, out=out, resume=True, stream=log)
    assert log.getvalue().splitlines()[0] == "6 done, 0 to run"


def test_a_failing_task_is_a_row_with_vp4ds_message(tmp_path, corpus):
    spec = {
        "scenarios": [str(tmp_path / "missing.yaml"), {"path": str(corpus / "split/seq.yaml"), "starts": [99]}],
        "planners": ["sequential"],
        "settings": {"render_scale": [0.05]},
    }
    rows = sweep.run(spec, out=tmp_path / "f.csv", workers=2)
    assert [r["ok"] for r in rows] == [False, False]
    assert "missing.yaml" in rows[0]["error"]
    assert "k = 99" in rows[1]["error"] and "10 start configurations" in rows[1]["error"]
    # A refusal over the memory budget, in the worker.
    spec = {"scenarios": [str(corpus / "split/seq.yaml")], "planners": ["sequential"], "settings": {"render_scale": [1.0]}}
    (row,) = sweep.run(spec, out=tmp_path / "m.csv", workers=1, memory_budget=1 << 20)
    assert not row["ok"] and "budget" in row["error"], row


def test_progress_and_the_command_line(tmp_path, spec):
    log = io.StringIO()
    sweep.run({**spec, "scenarios": spec["scenarios"][:1]}, out=tmp_path / "p.csv", progress=True, stream=log)
    shown = log.getvalue()
    assert "2/2 done, 0 running, 0 failed, ETA 0 s" in shown and "0/2 done" in shown, shown
    path = tmp_path / "spec.json"  # JSON is YAML
    path.write_text(json.dumps({**spec, "scenarios": [spec["scenarios"][0], str(tmp_path / "gone.json")]}))
    run = subprocess.run(
        [sys.executable, "-m", "vp4d.sweep", str(path), "--out", str(tmp_path / "c.parquet"), "--workers", "2"],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 1, run.stderr  # one scenario failed
    assert "| scenario | planner | tasks | failed | mean view reward | sd | per drone | sd |" in run.stdout
    assert (tmp_path / "c.parquet").is_file() and (tmp_path / "c.csv").is_file()
    bad = subprocess.run([sys.executable, "-m", "vp4d.sweep", str(path), "--out", str(tmp_path / "c.txt")], capture_output=True, text=True)
    assert bad.returncode == 2 and "expected a .parquet or .csv file" in bad.stderr


@pytest.mark.parametrize(
    "change, words",
    [
        ({"stars": "all"}, "stars: not a spec key"),
        ({"planners": ["greedy"]}, "planners: 'greedy' is not a planner"),
        ({"settings": {"threads": [2]}}, "settings.threads: not a setting"),
        ({"settings": {"render_scale": 0.1}}, "settings.render_scale = 0.1: expected a non-empty list"),
        ({"starts": "some"}, "starts = 'some'"),
        ({"starts": "all"}, "has no starts.csv beside it"),
        ({"simulate": ["receding"]}, "simulate = ['receding']: expected a mapping of lists"),
        ({"simulate": {"modes": ["receding"]}}, "simulate.modes: not a simulation key"),
        ({"simulate": {"mode": ["online"]}}, "simulate.mode: 'online' is not a mode"),
        ({"simulate": {"predictor": ["kalman"]}}, "simulate.predictor: 'kalman' is not a predictor"),
        ({"simulate": {"deviation": []}}, "simulate.deviation = []: expected a non-empty list"),
        ({"simulate": {"seeds": [0.5]}}, "simulate.seeds: 0.5 is not a number"),
        ({"simulate": {"budget_ms": [0]}}, "simulate.budget_ms: 0 is not a number of milliseconds > 0"),
        ({"scenarios": ["nothing/*.yaml"]}, "matches no file"),
    ],
)
def test_bad_specs_are_refused_naming_the_key(tmp_path, spec, change, words):
    from conftest import ROOT

    base = {**spec, "scenarios": [str(ROOT / "examples/scenarios/tiny.json")]}
    with pytest.raises(sweep.SpecError) as e:
        sweep.run({**base, **change}, out=tmp_path / "x.csv")
    assert words in str(e.value)
    with pytest.raises(sweep.SpecError, match="engine = 'spark': expected local"):
        sweep.run(base, out=tmp_path / "x.csv", engine="spark")


def test_start_configurations_through_the_world(corpus):
    csv_path = corpus / "split/starts.csv"
    with vp4d.World.load(corpus / "split/seq.yaml") as world:
        assert world.start_configurations(csv_path) == 10
        rows = [line.split(",") for line in csv_path.read_text().splitlines()[1:]]
        drones = world.info.drones
        with world.with_starts(csv_path, 3) as moved:
            for d in range(drones):
                x, y, z = (float(v) for v in rows[3 * drones + d][:3])
                assert moved.drone(d).start[:3] == (x, y, z), "drone d at data row 3 * drones + d"
            assert world.drone(0).start[:2] != moved.drone(0).start[:2], "the world itself is unchanged"
        with pytest.raises(vp4d.OutOfRangeError, match="k = 10"):
            world.with_starts(csv_path, 10)
        with pytest.raises(vp4d.IoError, match="nowhere.csv"):
            world.start_configurations(corpus / "nowhere.csv")


@pytest.fixture(scope="module")
def simulations(examples):
    # split at 0 and 1 m, two seeds, offline and receding with two
    # predictors, unbudgeted: 12 simulations; and a failing start.
    return {
        "scenarios": [str(examples / "split.yaml")],
        "planners": ["view_search"],
        "simulate": {
            "mode": ["offline", "receding"],
            "predictor": ["observed", "script"],
            "deviation": [0, 1],
            "seeds": [2, 4],
            "budget_ms": [".inf"],
        },
    }


def test_simulation_rows_are_the_cli_s_bit_for_bit(cli, tmp_path, simulations, examples):
    rows = sweep.run(simulations, out=tmp_path / "s.parquet", workers=2)
    assert len(rows) == 2 * 2 * 3 and all(r["ok"] for r in rows), [r["error"] for r in rows]
    # In task order: deviation, seed, then offline and each predictor.
    assert [(r["deviation"], r["seed"], r["mode"], r["predictor"]) for r in rows[:4]] == [
        (0.0, 2, "offline", None), (0.0, 2, "receding", "observed"), (0.0, 2, "receding", "script"),
        (0.0, 4, "offline", None)]
    for r in rows:
        flags = ["--mode", r["mode"], "--deviation", repr(r["deviation"]), "--seed", str(r["seed"]), "--budget-ms", "inf"]
        if r["predictor"]:
            flags += ["--predictor", r["predictor"]]
        theirs = cli.json("simulate", r["scenario"], *flags, "--json", "-")
        assert r["realized_mean_view_reward"] == theirs["realized_mean_view_reward"], r
        assert r["realized_mean_view_reward_per_drone"] == theirs["realized_mean_view_reward_per_drone"]
        assert r["mean_view_reward"] == theirs["planned_mean_view_reward"]  # None receding
        for c in ("collisions", "actor_safety_violations", "actor_safety_violations_at_steps",
                  "drone_separation_violations", "safety_filtered_segments", "budget_exhausted_ticks"):
            assert r[c] == theirs[c], c
        assert r["failed_ticks"] == len(theirs["failed_ticks"]) and r["budget_ms"] is None
    # The deviation is the true actors': at 1 m they differ from the script.
    assert rows[0]["realized_mean_view_reward"] != rows[6]["realized_mean_view_reward"]
    # The Parquet file and the CSV agree; a resumed run finds nothing to do.
    table = pq.read_table(tmp_path / "s.parquet").to_pylist()
    assert list(table[0]) == sweep.columns(sweep.tasks(simulations, tmp_path))
    assert {"predictor", "realized_mean_view_reward", "tick_ms_p99"} <= set(table[0])
    assert same(sorted(table, key=lambda r: r["key"])) == same(sorted(sweep.read_rows(tmp_path / "s.csv"), key=lambda r: r["key"]))
    log = io.StringIO()
    again = sweep.run(simulations, out=tmp_path / "s.parquet", resume=True, stream=log)
    assert log.getvalue().splitlines()[0] == "12 done, 0 to run" and same(again) == same(rows)
    text = sweep.summary(rows)
    assert "| realized mean view reward | sd | collisions | actor safety violations |" in text
    offline_1m = [r["realized_mean_view_reward"] for r in rows if r["deviation"] == 1.0 and r["mode"] == "offline"]
    assert f"| 1 | offline | 2 | 0 | {sum(offline_1m) / 2:.1f} |" in text, text


def test_a_failing_simulation_is_a_row(tmp_path, simulations, corpus):
    spec = {**simulations, "scenarios": [{"path": str(corpus / "split/seq.yaml"), "starts": [99]}],
            "simulate": {"mode": ["offline"]}}
    (row,) = sweep.run(spec, out=tmp_path / "f.csv", workers=1)
    assert not row["ok"] and "k = 99" in row["error"] and row["mode"] == "offline"
    spec = {**simulations, "planners": ["formation"], "simulate": {"mode": ["receding"]}}
    (row,) = sweep.run(spec, out=tmp_path / "g.csv", workers=1)
    assert not row["ok"] and "plan.planner = formation" in row["error"], row
