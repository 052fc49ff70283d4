"""Analysis of stored experiment records: tables with 95 % confidence intervals, plots, markdown reports.

Reads only the records of :func:`golemm_verify.files.sweep.read_store`, keyed
by job id, so a report is the same whether the sweep ran at once, resumed, in
parallel or on a cluster.  The paper's numbers (Section 4, Appendix A.3) are
quoted beside ours; plots use a log scale where the paper's do (Figure 3(a)).
"""

from __future__ import annotations

import io
import math
import textwrap
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.errors import GolemmError
from ..files.world_file import write_atomic
from .experiments import VARIANTS, Settings

#: What Section 4 reports, quoted beside our numbers.
PAPER = {
    "fig3a": "GOLeMM optimally learnt or inferred the full task distribution in 99.81 % of runs (in the rest it "
             "missed 1 or 2 tasks); CQL and IQL learnt only a small subset (numbers only as a log-scale plot).",
    "fig3b": "GOL needs fewer steps than CQL and more than IQL to converge on one task; IQL failed to converge to an "
             "optimal policy for about 6.2 % (4 goals), 3.1 % (6), 0.3 % (8) and 0 % (more goals) of tasks.",
    "fig4": "Each symmetry cuts the steps until optimal convergence of the WVF; both together cut the most "
            "(plot only).",
}
PAPER_IQL_FAILURE = {4: 6.2, 6: 3.1, 8: 0.3}


def mean_ci(values) -> tuple[float, float, int]:
    """Mean and the half-width of its 95 % confidence interval (Student t), and the count."""
    x = np.asarray([v for v in values if v is not None], dtype=np.float64)
    n = len(x)
    if n == 0:
        return math.nan, math.nan, 0
    if n == 1:
        return float(x[0]), math.nan, 1
    from scipy import stats

    half = float(stats.t.ppf(0.975, n - 1) * x.std(ddof=1) / math.sqrt(n))
    return float(x.mean()), half, n


class RecordError(GolemmError):
    """A stored record lacks a field the analysis reads, or holds a value it cannot be."""


def _is_count(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _is_label(v) -> bool:
    return isinstance(v, str)


#: What each field the analysis reads must hold (a predicate and its name in the error).
_COUNT = (_is_count, "an integer >= 0")
_COUNT_OR_NONE = (lambda v: v is None or _is_count(v), "an integer >= 0 or null")
_BOOL = (lambda v: isinstance(v, bool), "true or false")
_OBJECT = (lambda v: isinstance(v, dict), "an object")
_LIST = (lambda v: isinstance(v, list), "a list")
_NUMBER = (_is_number, "a number")
_LABEL = (_is_label, "a string")
#: A traced inference failure (:func:`golemm_verify.learning.validation.explain_failure`).
_ENTRY = {"g": _LABEL, "a": _LABEL, "learned": _NUMBER, "exact": _NUMBER, "inferred_learned": _NUMBER,
          "inferred_exact": _NUMBER, "visits": _COUNT, "in_convergence_check": _BOOL}
_FAILURE = {"task": _LABEL, "start": _LABEL, "step": _COUNT, "s": _LABEL, "chosen_action": _LABEL,
            "optimal_action": _LABEL, "entry": _ENTRY, "optimal_entry": _ENTRY}
_CHECKPOINT = {"step": _COUNT, "tasks_inferred": _COUNT, "failures": _LIST}


def record_fields(experiment: str, algorithm: str) -> dict:
    """The fields a record of ``experiment`` / ``algorithm`` must hold for the analysis (name -> check)."""
    if experiment == "fig3a":
        out = {"tasks_total": _COUNT, "tasks_optimal": _COUNT, "steps_used": _COUNT}
        if algorithm == "gol":
            out.update(exact_inference_ok=_BOOL, checkpoints=_OBJECT)
        return out
    out = {"steps_to_optimal": _COUNT_OR_NONE, "converged": _BOOL}
    if algorithm == "gol" or experiment == "fig4":
        out["stored_values"] = _COUNT
    return out


def _check_fields(job_id: str, where: str, value: dict, fields: dict) -> None:
    for name, spec in fields.items():
        if name not in value:
            raise RecordError(f"job {job_id!r}: the record lacks the field {where}{name!r}")
        if isinstance(spec, dict):
            if not isinstance(value[name], dict):
                raise RecordError(f"job {job_id!r}: the record's field {where}{name!r} must be an object, "
                                  f"got {value[name]!r}")
            _check_fields(job_id, f"{where}{name!r}.", value[name], spec)
        elif not spec[0](value[name]):
            raise RecordError(f"job {job_id!r}: the record's field {where}{name!r} must be {spec[1]}, "
                              f"got {value[name]!r}")


def check_record(job_id: str, params: dict, record) -> None:
    """Refuse, naming the job and the field, a record the analysis of its experiment cannot read."""
    if not isinstance(record, dict):
        raise RecordError(f"job {job_id!r}: the record must be an object, got {type(record).__name__}")
    experiment, algorithm = params.get("experiment"), params.get("algorithm")
    _check_fields(job_id, "", record, record_fields(experiment, algorithm))
    if experiment == "fig3a":
        if record["tasks_optimal"] > record["tasks_total"]:
            raise RecordError(f"job {job_id!r}: the record's tasks_optimal {record['tasks_optimal']} exceeds "
                              f"tasks_total {record['tasks_total']}")
        for name, point in record.get("checkpoints", {}).items():
            if not isinstance(point, dict):
                raise RecordError(f"job {job_id!r}: the record's checkpoint {name!r} must be an object")
            _check_fields(job_id, f"checkpoints.{name!r}.", point, _CHECKPOINT)
            for j, failure in enumerate(point["failures"]):
                if not isinstance(failure, dict) or "s" not in failure:
                    raise RecordError(f"job {job_id!r}: the record's checkpoints.{name!r}.failures[{j}] must be "
                                      "an object with the field 's'")
                if failure["s"] is not None:
                    _check_fields(job_id, f"checkpoints.{name!r}.failures[{j}].", failure, _FAILURE)
    elif record["converged"] != (record["steps_to_optimal"] is not None):
        raise RecordError(f"job {job_id!r}: the record's converged {record['converged']} contradicts its "
                          f"steps_to_optimal {record['steps_to_optimal']!r}")


def by_run(records: dict[str, dict], jobs_params: dict[str, dict]) -> dict[tuple[int, str], dict[int, dict]]:
    """Records keyed by (goal count, algorithm), then by run index, each checked by :func:`check_record` first.

    Within a key, runs follow the order of ``jobs_params`` (the sweep's jobs), so that the report does not
    depend on the order in which parallel runs reached the store.
    """
    unknown = [job_id for job_id in records if job_id not in jobs_params]
    if unknown:
        raise RecordError(f"job {unknown[0]!r}: a record of no job of these settings")
    out: dict[tuple[int, str], dict[int, dict]] = defaultdict(dict)
    for job_id, p in jobs_params.items():  # the jobs' order, not the store's (which runs finished first)
        if job_id in records:
            check_record(job_id, p, records[job_id])
            out[(int(p["goals"]), p["algorithm"])][int(p["run"])] = records[job_id]
    return out


def in_job_order(runs: dict[tuple[int, str], dict[int, dict]]) -> dict[tuple[int, str], list[dict]]:
    """:func:`by_run`'s records without their run indices, in the sweep's job order."""
    return {key: list(by_index.values()) for key, by_index in runs.items()}


def group(records: dict[str, dict], jobs_params: dict[str, dict]) -> dict[tuple[int, str], list[dict]]:
    """Records grouped by (goal count, algorithm) in the sweep's job order (:func:`by_run` without run indices)."""
    return in_job_order(by_run(records, jobs_params))


def _fmt(mean: float, half: float) -> str:
    if math.isnan(mean):
        return "-"
    if math.isnan(half):
        return f"{mean:,.4g}"
    return f"{mean:,.4g} ± {half:,.3g}"


@dataclass(frozen=True)
class Point:
    """One plotted point: a goal count's mean over the runs that count, its 95 % CI and the run counts.

    ``values`` are the per-run values the mean is over (``None`` for a run that did not converge, in
    Figures 3(b) and 4, whose means are over converged runs only); ``used`` of ``runs`` enter the mean.
    """

    goals: int
    mean: float
    half: float
    used: int
    runs: int
    values: tuple


def tables(s: Settings, grouped) -> tuple[list[str], dict[str, list[Point]]]:
    """Markdown table lines and the plotted series ``{algorithm: [Point, ...]}`` in goal-count order."""
    series: dict[str, list[Point]] = defaultdict(list)
    lines = []
    if s.experiment == "fig3a":
        lines += ["| goals | tasks | algorithm | tasks learnt or inferred (mean ± 95 % CI) | runs with every task | "
                  "runs | steps used (mean) |", "|---|---|---|---|---|---|---|"]
        for k in s.goal_counts:
            for a in s.algorithms:
                recs = grouped.get((k, a), [])
                if not recs:
                    continue
                values = tuple(r["tasks_optimal"] for r in recs)
                m, h, n = mean_ci(values)
                full = sum(r["tasks_optimal"] == r["tasks_total"] for r in recs)
                steps = np.mean([r["steps_used"] for r in recs])
                lines.append(f"| {k} | {2**k} | {a.upper()} | {_fmt(m, h)} | {full} ({100 * full / n:.1f} %) | {n} | "
                             f"{steps:,.0f} |")
                series[a].append(Point(k, m, h, n, len(recs), values))
    else:
        lines += ["| goals | algorithm | steps until optimal convergence (mean ± 95 % CI, converged runs) | "
                  "converged | runs | stored values |", "|---|---|---|---|---|---|"]
        for k in s.goal_counts:
            for a in s.algorithms:
                recs = grouped.get((k, a), [])
                if not recs:
                    continue
                values = tuple(r["steps_to_optimal"] for r in recs)
                m, h, n_conv = mean_ci(values)
                stored = recs[0].get("stored_values", "-")
                stored = f"{stored:,}" if isinstance(stored, int) else stored
                lines.append(f"| {k} | {a} | {_fmt(m, h)} | {n_conv} of {len(recs)} ({100 * n_conv / len(recs):.1f} %)"
                             f" | {len(recs)} | {stored} |")
                series[a].append(Point(k, m, h, n_conv, len(recs), values))
    return lines, dict(series)


#: The paired comparisons of each steps experiment: (variant, baseline), the runs paired by run index.
PAIRS = {
    "fig3b": (("gol", "cql"), ("iql", "gol")),
    "fig4": (("termination", "none"), ("homogeneity", "none"), ("both", "none"), ("both", "homogeneity")),
}


def paired_steps(variant: dict[int, dict], baseline: dict[int, dict]) -> tuple[list[int], int]:
    """Per-run differences of steps to optimal convergence, ``variant - baseline``, and the number of pairs.

    Both map a run index to its record.  Runs of the two algorithms with the same index share the world, the
    task, the evaluation starts and the learner's seed (``experiments._seeds``), so they pair; a pair needs
    both runs stored, and a difference is taken where both converged.

    >>> paired_steps({0: {"steps_to_optimal": 5}, 1: {"steps_to_optimal": None}, 2: {"steps_to_optimal": 1}},
    ...              {0: {"steps_to_optimal": 7}, 1: {"steps_to_optimal": 3}})
    ([-2], 2)
    """
    runs = sorted(set(variant) & set(baseline))
    diffs = [variant[r]["steps_to_optimal"] - baseline[r]["steps_to_optimal"] for r in runs
             if variant[r]["steps_to_optimal"] is not None and baseline[r]["steps_to_optimal"] is not None]
    return diffs, len(runs)


def paired_table(s: Settings, runs: dict[tuple[int, str], dict[int, dict]]) -> list[str]:
    """Markdown lines: per goal count and pair of :data:`PAIRS`, the mean paired difference, its 95 % CI, counts.

    ``runs`` is :func:`by_run`'s.  A difference whose interval excludes 0 is a gain (negative) or a loss
    (positive) that the paired runs resolve even where the two means' own intervals overlap.
    """
    pairs = [(v, b) for v, b in PAIRS.get(s.experiment, ()) if v in s.algorithms and b in s.algorithms]
    if not pairs:
        return []
    lines = ["| goals | variant - baseline | paired difference of steps (mean ± 95 % CI) | runs with fewer / equal / "
             "more steps | pairs where both converged |", "|---|---|---|---|---|"]
    for k in s.goal_counts:
        for v, b in pairs:
            if (k, v) not in runs or (k, b) not in runs:
                continue
            diffs, n = paired_steps(runs[(k, v)], runs[(k, b)])
            m, h, _ = mean_ci(diffs)
            fewer, equal = sum(d < 0 for d in diffs), sum(d == 0 for d in diffs)
            lines.append(f"| {k} | {v} - {b} | {_fmt(m, h)} | {fewer} / {equal} / {len(diffs) - fewer - equal} | "
                         f"{len(diffs)} of {n} |")
    return lines


def gol_checkpoints(s: Settings, grouped) -> list[str]:
    """Figure 3(a): tasks inferred from the WVF at the moment each convergence check first passed."""
    lines = ["| goals | check that first passed | runs where it passed | runs then inferring every task | "
             "tasks inferred (mean) | mean step |", "|---|---|---|---|---|---|"]
    for k in s.goal_counts:
        recs = grouped.get((k, "gol"), [])
        for name in ("task", "reachable-goals", "all-goals"):
            pts = [r["checkpoints"][name] for r in recs if name in r.get("checkpoints", {})]
            if not pts:
                lines.append(f"| {k} | {name} | 0 of {len(recs)} | - | - | - |")
                continue
            every = sum(p["tasks_inferred"] == 2**k for p in pts)
            lines.append(f"| {k} | {name} | {len(pts)} of {len(recs)} | {every} ({100 * every / len(pts):.1f} %) | "
                         f"{np.mean([p['tasks_inferred'] for p in pts]):.2f} of {2**k} | "
                         f"{np.mean([p['step'] for p in pts]):,.0f} |")
    return lines


def failure_examples(s: Settings, grouped, limit: int = 4) -> list[str]:
    """Inference failures recorded at the GOL checkpoints, each traced to its learned entries."""
    from .validation import describe_failure

    out = []
    for name in dict.fromkeys(("task", s.criterion)):
        for (k, a), recs in sorted(grouped.items()):
            if a != "gol":
                continue
            for r in recs:
                for f in r.get("checkpoints", {}).get(name, {}).get("failures", []):
                    if sum(line.startswith(f"- at the `{name}`") for line in out) >= limit or f.get("s") is None:
                        continue
                    text = describe_failure(f)
                    out.append(f"- at the `{name}` check, {k} goals, task {f['task']}: {text}.")
    return out


#: Marker and line style per curve, in the order of the settings' algorithms.
STYLES = (("o", "-"), ("s", "--"), ("^", "-."), ("D", ":"))


def possible_range(s: Settings, goals: int) -> tuple[float, float]:
    """The values a plotted mean can take: ``[0, 2^k]`` tasks (Figure 3(a)), else ``[eval_every, max_steps]``.

    The first evaluation is after ``eval_every`` steps and no run trains past ``max_steps``, so a mean of
    steps until optimal convergence lies in that range; a mean of task counts lies in ``[0, 2^k]``.  A
    Student-t interval can reach past it (skewed or bounded values, few runs): the plot cuts it there
    and marks the cut end.
    """
    if s.experiment == "fig3a":
        return 0.0, float(2**goals)
    return float(s.eval_every), float(s.max_steps)


def coinciding(series: dict[str, list[Point]]) -> list[tuple[str, str]]:
    """Pairs of curves whose per-run values are identical at every goal count (one would hide the other)."""
    names = list(series)
    out = []
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            pa = {p.goals: p.values for p in series[a]}
            pb = {p.goals: p.values for p in series[b]}
            if pa and pa == pb:
                out.append((a, b))
    return out


def _run_counts(points: list[Point]) -> str:
    counts = sorted({p.runs for p in points})
    return f"{counts[0]}" if len(counts) == 1 else f"{counts[0]}-{counts[-1]}"


def plot_notes(s: Settings, series: dict[str, list[Point]]) -> list[str]:
    """The text printed under the figure: runs, the interval's definition, coinciding or missing curves."""
    name = (lambda a: a.upper()) if s.experiment != "fig4" else (lambda a: a)
    bars = ("Bars: 95 % confidence interval of the mean (Student t over runs), cut to the range a mean can "
            "take" + (" ([0, 2^k] tasks)" if s.experiment == "fig3a" else
                      f" ([{s.eval_every:,}, {s.max_steps:,}] steps)") + "; a cut end is marked x.")
    if s.experiment == "fig3a":
        notes = [bars, "Y axis: logarithmic above 1 task, linear from 0 to 1 (so that 0 tasks can be drawn). "
                 f"Quota: {s.quota:,} steps per run; points of one goal count are drawn side by side."]
    else:
        notes = [bars, "Means over converged runs only; 'c/n' beside a point: c of its n runs converged within "
                 f"{s.max_steps:,} steps (shown where c < n); a hollow marker on the step cap: no run converged."]
    for a, b in coinciding(series):
        notes.append(f"{name(a)} and {name(b)} coincide: identical values in every run at every goal count "
                     "(drawn side by side).")
    if any(p.used == 1 for pts in series.values() for p in pts):
        notes.append("A point over one run has no interval.")
    for a, pts in series.items():
        if all(p.used == 0 for p in pts):
            notes.append(f"{name(a)}: no run converged at any goal count; it has no mean to plot.")
    return notes


def plot(s: Settings, series: dict[str, list[Point]], path: Path) -> bool:
    """Write the figure as PNG (atomically); False when matplotlib is not installed.

    The bytes are a function of ``s`` and ``series`` (and of matplotlib's version): no date, no
    software tag, fixed size and resolution.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import matplotlib.ticker
    except ImportError:
        return False
    name = (lambda a: a.upper()) if s.experiment != "fig4" else (lambda a: a)
    fig = plt.figure(figsize=(9, 5.6), dpi=100)
    ax = fig.add_axes((0.12, 0.25, 0.57, 0.68))
    algorithms = [a for a in s.algorithms if a in series]
    step = 0.09
    goals_all = sorted(s.goal_counts)
    for j, a in enumerate(algorithms):
        pts = series[a]
        marker, linestyle = STYLES[j % len(STYLES)]
        color = f"C{j}"
        dx = (j - (len(algorithms) - 1) / 2) * step
        have = [p for p in pts if p.used > 0]
        x = np.array([p.goals + dx for p in have])
        m = np.array([p.mean for p in have])
        lows, highs, cut_x, cut_y = [], [], [], []
        for p in have:
            lo, hi = possible_range(s, p.goals)
            half = 0.0 if math.isnan(p.half) else p.half
            for bound, cut in ((lo, p.mean - half < lo), (hi, p.mean + half > hi)):
                if cut:
                    cut_x.append(p.goals + dx)
                    cut_y.append(bound)
            lows.append(p.mean - max(p.mean - half, lo))
            highs.append(min(p.mean + half, hi) - p.mean)
        label = f"{name(a)}, {_run_counts(pts)} runs per point"
        if not have:
            ax.plot([], [], marker=marker, linestyle=linestyle, color=color, markerfacecolor="none",
                    label=label + ": none converged")
        else:
                ax.errorbar(x, m, yerr=[lows, highs], marker=marker, linestyle=linestyle, color=color, capsize=3,
                        markersize=6, label=label)
        if cut_x:
            ax.plot(cut_x, cut_y, linestyle="none", marker="x", color=color, markersize=7)
        if s.experiment != "fig3a":
            for p, xi, mi in zip(have, x, m, strict=True):
                if p.used < p.runs:
                    ax.annotate(f"{p.used}/{p.runs}", (xi, mi), textcoords="offset points", xytext=(5, 5),
                                fontsize=7, color=color)
            missing = [p for p in pts if p.used == 0]
            if missing:
                ax.plot([p.goals + dx for p in missing], [s.max_steps] * len(missing), linestyle="none",
                        marker=marker, markerfacecolor="none", color=color, markersize=8)
                for p in missing:
                    ax.annotate(f"0/{p.runs}", (p.goals + dx, s.max_steps), textcoords="offset points",
                                xytext=(5, -11), fontsize=7, color=color)
    if s.experiment == "fig3a":
        k = np.array(goals_all)
        ax.hlines(2.0**k, k - 0.4, k + 0.4, color="black", linestyle=(0, (1, 1)), linewidth=1.4,
                  label="$2^k$ tasks: the whole distribution")
        ax.set_yscale("symlog", linthresh=1.0, linscale=0.4)
        ax.set_ylim(-0.08, 2.0 ** max(goals_all) * 1.6)
        ticks = [0, *(2**j for j in range(max(goals_all) + 1))]
        ax.yaxis.set_major_locator(matplotlib.ticker.FixedLocator(ticks))
        ax.yaxis.set_major_formatter(matplotlib.ticker.FixedFormatter([str(t) for t in ticks]))
        ax.yaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_ylabel("tasks learnt or inferred (mean over runs)")
    else:
        ax.axhline(s.max_steps, color="grey", linestyle=(0, (4, 2)), linewidth=1,
                   label=f"step cap, {s.max_steps:,}")
        ax.set_yscale("log")
        ax.set_ylabel("steps until optimal convergence\n(mean over converged runs only)")
    ax.set_xlabel("number of goals")
    ax.set_xticks(goals_all)
    ax.xaxis.set_major_locator(matplotlib.ticker.FixedLocator(goals_all))
    ax.set_xlim(min(goals_all) - 0.5, max(goals_all) + 0.5)
    ax.set_title({"fig3a": "Figure 3(a): tasks within the step quota", "fig3b": "Figure 3(b): one task",
                  "fig4": "Figure 4: symmetry ablation (GOL)"}[s.experiment]
                 + f", {s.width}x{s.height} grid", fontsize=11)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, frameon=False)
    ax.grid(True, which="both", alpha=0.3)
    fig.text(0.02, 0.145, "\n".join(textwrap.fill(n, 150) for n in plot_notes(s, series)), fontsize=7.5,
             va="top", ha="left")
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None})
    write_atomic(path, buffer.getvalue())
    plt.close(fig)
    return True


def report(s: Settings, records: dict[str, dict], jobs_params: dict[str, dict], plot_name: str | None,
           provenance_name: str | None = None, *, runs: dict | None = None) -> str:
    """The markdown report of one experiment: a function of the settings and the stored records only.

    Versions and timings are provenance, not content: they go to ``provenance_name`` (a file the
    report names), never into the report, so that rerunning on another machine gives the same bytes.
    ``runs`` is :func:`by_run` of ``records`` when the caller has it already (each record is checked once).
    """
    runs = by_run(records, jobs_params) if runs is None else runs
    grouped = in_job_order(runs)
    lines, _ = tables(s, grouped)
    title = {"fig3a": "Figure 3(a): tasks learnt or inferred within a step quota",
             "fig3b": "Figure 3(b): steps until optimal convergence on one task",
             "fig4": "Figure 4: the symmetry ablation"}[s.experiment]
    out = [f"# {title}", "", f"{len(records)} runs of {len(jobs_params)}; every value below is measured against "
           "the exact oracle (greedy returns equal to the exact optimal return, as rationals).", ""]
    if plot_name:
        out += [f"![{s.experiment}]({plot_name})", ""]
    out += lines + [""]
    if s.experiment == "fig3a" and "gol" in s.algorithms:
        out += ["## GOL: what inference gives at each convergence check", "",
                "GOL keeps learning until its criterion passes; on the way it records, when each check first "
                "passes, how many of the 2^k tasks the policy inferred from the *learned* WVF solves optimally "
                "from every evaluation start.", ""] + gol_checkpoints(s, grouped) + [""]
        examples = failure_examples(s, grouped)
        if examples:
            out += ["Inference failures, with the learned entries they came from:", ""] + examples
            out += [""]
        exact_ok = [r.get("exact_inference_ok") for (k, a), rs in grouped.items() if a == "gol" for r in rs]
        out += [f"Zero-shot inference from the *exact* WVF (same penalty) was optimal for every task from every "
                f"start in {sum(bool(x) for x in exact_ok)} of {len(exact_ok)} runs.", ""]
    if s.experiment == "fig3b" and "iql" in s.algorithms:
        out += ["IQL runs that did not converge within the step cap, against the paper's failure rates:", "",
                "| goals | ours | paper |", "|---|---|---|"]
        for k in s.goal_counts:
            recs = grouped.get((k, "iql"), [])
            if recs:
                fail = 100 * sum(not r["converged"] for r in recs) / len(recs)
                paper = PAPER_IQL_FAILURE.get(k, "0 (more than 8 goals)" if k > 8 else "-")
                out.append(f"| {k} | {fail:.1f} % of {len(recs)} | {paper} |")
        out += [""]
    paired = paired_table(s, runs)
    if paired:
        out += ["## Paired runs", "",
                "Runs with the same index share the world, task, evaluation starts and learner seed, so each "
                "variant's steps can be compared run by run with its baseline's (differences where both "
                "converged; Student-t 95 % interval of the mean difference).", ""] + paired + [""]
    out += ["## The paper", "", PAPER[s.experiment], ""]
    out += ["## Parameters", "", "| setting | value |", "|---|---|"]
    for key, value in s.as_params().items():
        out.append(f"| {key} | {value} |")
    if s.experiment == "fig4":
        out += ["", "Variants: " + ", ".join(f"{k} = (termination {v[0]}, homogeneity {v[1]})"
                                             for k, v in VARIANTS.items())]
    if provenance_name:
        out += ["", f"Versions, machine and wall times of the invocations that wrote this report: "
                f"[{provenance_name}]({provenance_name}) (provenance, not part of the result)."]
    return "\n".join(out) + "\n"
