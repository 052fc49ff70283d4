"""Experiment reports are functions of their store and settings; stored runs recompute byte for byte.

* A tiny sweep run through the CLI, then ``experiment --report-only``: the same report and plot bytes,
  whatever the versions recorded as provenance and whatever order the runs reached the store in; a
  store lacking a run or holding a record without a field is refused by name.
* The committed quick stores (``reports/experiments/fig3a|fig3b|fig4.jsonl``, written by
  ``python -m golemm_verify experiment NAME --processes 2``): their reports and plots regenerate from
  the store byte for byte, their job params are the current code's, and their two cheapest runs each
  recompute to the stored line byte for byte (all runs: ``-m slow``).

``GOLEMM_QUICK_STORES=DIR`` points the second group at stores regenerated elsewhere.
"""

from __future__ import annotations

import json
import os
import random
import shutil
from pathlib import Path

import pytest

from golemm_verify.cli import experiment as experiment_cli
from golemm_verify.cli import main
from golemm_verify.files.sweep import Job, _record_line, run_sweep
from golemm_verify.learning import experiments as E

REPO = Path(__file__).resolve().parent.parent
COMMITTED = REPO / "reports" / "experiments"
STORES = Path(os.environ.get("GOLEMM_QUICK_STORES", COMMITTED))
QUICK = ("fig3a", "fig3b", "fig4")
#: Committed stores written before the current job params (commit 24f37e4); the coordinator regenerates them
#: with the commands in the reason and empties this set (strict xfail: a regenerated store fails until then).
STALE: set = set()  # quick stores that predate the current settings (none: regenerated with this code)

TINY = ["experiment", "fig4", "--grid", "3x2", "--goal-counts", "2", "--runs", "2", "--max-steps", "60000",
        "--eval-starts", "2", "--no-progress"]


def _quick(name: str):
    marks = [pytest.mark.xfail(strict=True, reason=f"{STORES / name}.jsonl predates the current job params; "
                                                    f"regenerate: python -m golemm_verify experiment {name} "
                                                    "--processes 2")] if name in STALE else []
    return pytest.param(name, marks=marks, id=name)


@pytest.fixture(scope="module")
def tiny_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny")
    assert main([*TINY, "--out-dir", str(out)]) == 0
    return out


def _regenerate(src: Path, dst: Path, name: str = "fig4", args=TINY) -> None:
    dst.mkdir(exist_ok=True)
    shutil.copy(src / f"{name}.jsonl", dst / f"{name}.jsonl")
    assert main([*args, "--report-only", "--out-dir", str(dst)]) == 0


# ---------------------------------------------------------------------- the report's inputs
def test_report_only_rewrites_the_same_bytes_whatever_the_versions(tiny_sweep, tmp_path, monkeypatch):
    monkeypatch.setattr(experiment_cli, "_versions", lambda: {"python": "0.0", "numpy": "9.9", "numba": "none"})
    _regenerate(tiny_sweep, tmp_path)
    for ext in ("md", "png"):
        assert (tmp_path / f"fig4.{ext}").read_bytes() == (tiny_sweep / f"fig4.{ext}").read_bytes(), ext
    text = (tmp_path / "fig4.md").read_text()
    assert "9.9" not in text and "python" not in text
    provenance = [json.loads(line) for line in (tmp_path / "fig4.provenance.jsonl").read_text().splitlines()]
    assert provenance[-1]["report_only"] and provenance[-1]["versions"]["numpy"] == "9.9"
    first = json.loads((tiny_sweep / "fig4.provenance.jsonl").read_text().splitlines()[0])
    assert first["runs_run"] == first["runs_reported"] == 8 and first["wall_seconds"] > 0


def test_the_report_does_not_depend_on_the_order_runs_reached_the_store(tiny_sweep, tmp_path):
    lines = (tiny_sweep / "fig4.jsonl").read_text().splitlines(keepends=True)
    body = lines[1:]
    random.Random(5).shuffle(body)
    assert body != lines[1:]
    (tmp_path / "fig4.jsonl").write_text("".join([lines[0], *body]))
    assert main([*TINY, "--report-only", "--out-dir", str(tmp_path)]) == 0
    for ext in ("md", "png"):
        assert (tmp_path / f"fig4.{ext}").read_bytes() == (tiny_sweep / f"fig4.{ext}").read_bytes(), ext


def test_report_only_refuses_a_store_lacking_runs(tiny_sweep, tmp_path, capsys):
    lines = (tiny_sweep / "fig4.jsonl").read_text().splitlines(keepends=True)
    (tmp_path / "fig4.jsonl").write_text("".join(lines[:-3]))
    assert main([*TINY, "--report-only", "--out-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "holds 5 of the 8 runs of these settings; 3 are missing" in err and err.count("\n") == 1
    assert not (tmp_path / "fig4.md").exists() and not (tmp_path / "fig4.provenance.jsonl").exists()
    assert main([*TINY, "--report-only", "--processes", "2", "--out-dir", str(tmp_path)]) == 2
    assert "--report-only runs nothing" in capsys.readouterr().err
    (tmp_path / "fig4.jsonl").unlink()
    assert main([*TINY, "--report-only", "--out-dir", str(tmp_path)]) == 2
    assert "fig4.jsonl: no such sweep store" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_allow_missing_reports_the_runs_a_store_holds_and_nothing_from_an_empty_one(tiny_sweep, tmp_path, capsys):
    lines = (tiny_sweep / "fig4.jsonl").read_text().splitlines(keepends=True)
    (tmp_path / "fig4.jsonl").write_text("".join(lines[:-3]))
    assert main([*TINY, "--report-only", "--allow-missing", "--out-dir", str(tmp_path)]) == 0
    text = (tmp_path / "fig4.md").read_text()
    assert "5 runs of 8;" in text
    table = text.split("| goals | algorithm | steps until", 1)[1].split("\n\n", 1)[0].splitlines()[2:]
    runs = {row.split(" | ")[1]: int(row.split(" | ")[-2]) for row in table}
    assert runs == {"none": 2, "termination": 2, "homogeneity": 1}, table  # each row: its own run count
    provenance = json.loads((tmp_path / "fig4.provenance.jsonl").read_text().splitlines()[-1])
    assert provenance["runs_reported"] == 5
    assert main([*TINY, "--allow-missing", "--out-dir", str(tmp_path)]) == 2
    assert "--allow-missing belongs to --report-only" in capsys.readouterr().err
    (tmp_path / "fig4.jsonl").write_text(lines[0])
    assert main([*TINY, "--report-only", "--allow-missing", "--out-dir", str(tmp_path)]) == 2
    assert "holds none of the 8 runs of these settings" in capsys.readouterr().err


@pytest.mark.parametrize("change,field", [
    (lambda r: {}, "the record lacks the field 'steps_to_optimal'"),
    (lambda r: {k: v for k, v in r.items() if k != "converged"}, "the record lacks the field 'converged'"),
    (lambda r: r | {"steps_to_optimal": "many"}, "'steps_to_optimal' must be an integer >= 0 or null"),
    (lambda r: r | {"converged": not r["converged"]}, "contradicts its steps_to_optimal"),
])
def test_a_record_missing_a_field_is_refused_naming_job_and_field(tiny_sweep, tmp_path, capsys, change, field):
    lines = (tiny_sweep / "fig4.jsonl").read_text().splitlines()
    entry = json.loads(lines[3])
    entry["record"] = change(entry["record"])
    lines[3] = json.dumps(entry, separators=(",", ":"))
    (tmp_path / "fig4.jsonl").write_text("\n".join(lines) + "\n")
    assert main([*TINY, "--report-only", "--out-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: job {entry['id']!r}: ") and field in err, err


def test_records_are_grouped_in_the_jobs_order_not_the_stores():
    from golemm_verify.learning.analysis import group

    s = E.settings("fig3b", goal_counts=(2,), runs=3, algorithms=("gol",))
    params = {j.id: j.params for j in E.jobs(s)}
    ids = list(params)
    records = {ids[i]: {"steps_to_optimal": 2000 * (i + 1), "converged": True, "stored_values": 1}
               for i in (2, 0, 1)}
    assert [r["steps_to_optimal"] for r in group(records, params)[(2, "gol")]] == [2000, 4000, 6000]


# ---------------------------------------------------------------------- the committed quick stores
def _store_lines(name: str) -> tuple[dict, list[str]]:
    lines = (STORES / f"{name}.jsonl").read_text(encoding="utf-8").splitlines()
    return json.loads(lines[0]), lines[1:]


def _cheapest(name: str, count: int = 2) -> list[tuple[Job, str]]:
    """The ``count`` stored runs that trained the fewest steps (ties by id), with their stored lines."""
    _, lines = _store_lines(name)
    entries = [(json.loads(line), line) for line in lines]
    cost = "steps_used" if name == "fig3a" else "steps_run"
    entries.sort(key=lambda e: (e[0]["record"][cost], e[0]["id"]))
    return [(Job(e["id"], e["params"]), line) for e, line in entries[:count]]


@pytest.mark.parametrize("name", [_quick(n) for n in QUICK])
def test_committed_quick_report_and_plot_regenerate_from_the_store(name, tmp_path):
    s = E.settings(name)
    header, lines = _store_lines(name)
    assert header["sweep_params"] == s.run_params(), "the store was written with other settings"
    jobs = {j.id: j.params for j in E.jobs(s)}
    stored = {json.loads(line)["id"]: json.loads(line)["params"] for line in lines}
    assert stored == jobs, "the store's jobs are not the current code's jobs of the quick sweep"
    # runs reach a store in the order they finish: regenerate from the reversed order
    (tmp_path / f"{name}.jsonl").write_text("\n".join([json.dumps(header, separators=(",", ":")), *lines[::-1]])
                                            + "\n", encoding="utf-8")
    experiment_cli.write_report(s, tmp_path / f"{name}.jsonl", tmp_path, name, f"golemm-verify/{name}",
                                require_all=True)
    assert (tmp_path / f"{name}.md").read_bytes() == (STORES / f"{name}.md").read_bytes()
    drawn_by = json.loads((STORES / f"{name}.provenance.jsonl").read_text().splitlines()[-1])["versions"]
    here = experiment_cli._versions()
    if any(drawn_by.get(k) != here.get(k) for k in ("matplotlib", "freetype")):
        pytest.skip(f"{name}.png was drawn by matplotlib {drawn_by.get('matplotlib')} / freetype "
                    f"{drawn_by.get('freetype')}; its bytes are compared under the same versions only")
    assert (tmp_path / f"{name}.png").read_bytes() == (STORES / f"{name}.png").read_bytes()


@pytest.mark.parametrize("name", [_quick(n) for n in QUICK])
def test_the_cheapest_committed_quick_runs_recompute_byte_for_byte(name):
    header, _ = _store_lines(name)
    assert header["sweep_params"] == E.settings(name).run_params(), "the store was written with other settings"
    for job, line in _cheapest(name):
        assert _record_line(job, E.run_job(job)) == line, job.id


@pytest.mark.slow
@pytest.mark.parametrize("name", [_quick(n) for n in QUICK])
def test_every_committed_quick_run_recomputes_byte_for_byte(name, tmp_path):
    s = E.settings(name)
    run_sweep(E.jobs(s), E.run_job, tmp_path / "store.jsonl", sweep_id=f"golemm-verify/{name}",
              sweep_params=s.run_params(), processes=2, progress=False)
    ours = (tmp_path / "store.jsonl").read_text(encoding="utf-8").splitlines()
    committed = (STORES / f"{name}.jsonl").read_text(encoding="utf-8").splitlines()
    assert ours[0] == committed[0]
    assert sorted(ours[1:]) == sorted(committed[1:])
