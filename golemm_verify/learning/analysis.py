"""Analysis of stored experiment records: tables with 95 % confidence intervals, plots, markdown reports.

Reads only the records of :func:`golemm_verify.learning.sweep.read_store`, keyed
by job id, so a report is the same whether the sweep ran at once, resumed, in
parallel or on a cluster.  The paper's numbers (Section 4, Appendix A.3) are
quoted beside ours; plots use a log scale where the paper's do (Figure 3(a)).
"""

from __future__ import annotations

import io
import math
from collections import defaultdict
from pathlib import Path

import numpy as np

from ..world_file import write_atomic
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


def group(records: dict[str, dict], jobs_params: dict[str, dict]) -> dict[tuple[int, str], list[dict]]:
    """Records grouped by (goal count, algorithm)."""
    out: dict[tuple[int, str], list[dict]] = defaultdict(list)
    for job_id, rec in records.items():
        p = jobs_params[job_id]
        out[(int(p["goals"]), p["algorithm"])].append(rec)
    return out


def _fmt(mean: float, half: float) -> str:
    if math.isnan(mean):
        return "-"
    if math.isnan(half):
        return f"{mean:,.4g}"
    return f"{mean:,.4g} ± {half:,.3g}"


def tables(s: Settings, grouped) -> tuple[list[str], dict]:
    """Markdown table lines and the plotted series {algorithm: [(goals, mean, half)]}."""
    series: dict[str, list] = defaultdict(list)
    lines = []
    if s.experiment == "fig3a":
        lines += ["| goals | tasks | algorithm | tasks learnt or inferred (mean ± 95 % CI) | runs with every task | "
                  "runs | steps used (mean) |", "|---|---|---|---|---|---|---|"]
        for k in s.goal_counts:
            for a in s.algorithms:
                recs = grouped.get((k, a), [])
                if not recs:
                    continue
                m, h, n = mean_ci([r["tasks_optimal"] for r in recs])
                full = sum(r["tasks_optimal"] == r["tasks_total"] for r in recs)
                steps = np.mean([r["steps_used"] for r in recs])
                lines.append(f"| {k} | {2**k} | {a.upper()} | {_fmt(m, h)} | {full} ({100 * full / n:.1f} %) | {n} | "
                             f"{steps:,.0f} |")
                series[a].append((k, m, h))
    else:
        lines += ["| goals | algorithm | steps until optimal convergence (mean ± 95 % CI, converged runs) | "
                  "converged | runs | stored values |", "|---|---|---|---|---|---|"]
        for k in s.goal_counts:
            for a in s.algorithms:
                recs = grouped.get((k, a), [])
                if not recs:
                    continue
                m, h, n_conv = mean_ci([r["steps_to_optimal"] for r in recs])
                stored = recs[0].get("stored_values", "-")
                stored = f"{stored:,}" if isinstance(stored, int) else stored
                lines.append(f"| {k} | {a} | {_fmt(m, h)} | {n_conv} of {len(recs)} ({100 * n_conv / len(recs):.1f} %)"
                             f" | {len(recs)} | {stored} |")
                series[a].append((k, m, h))
    return lines, series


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
    for name in ("task", s.criterion):
        for (k, a), recs in sorted(grouped.items()):
            if a != "gol":
                continue
            for r in recs:
                for f in r.get("checkpoints", {}).get(name, {}).get("failures", []):
                    if sum(line.startswith(f"- at the `{name}`") for line in out) >= limit or f.get("s") is None:
                        continue
                    if "inferred_learned" in f.get("entry", {}):
                        text = describe_failure(f)
                    else:  # records written before the optimal action was traced too
                        e = f["entry"]
                        text = (f"from {f['start']}: at {f['s']} the inferred policy takes {f['chosen_action']} "
                                f"(optimal {f['optimal_action']}); the max came from the learned Q-bar(s, "
                                f"g={e['g']}, a={e['a']}) = {e['learned']:.4g}, exact {e['exact']:.6g}, after "
                                f"{e['visits']} updates")
                    out.append(f"- at the `{name}` check, {k} goals, task {f['task']}: {text}.")
    return out


def plot(s: Settings, series: dict, path: Path) -> bool:
    """Write the figure as PNG (atomically); False when matplotlib is not installed."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import matplotlib.ticker
    except ImportError:
        return False
    fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
    for a, pts in series.items():
        pts = [p for p in pts if not math.isnan(p[1])]
        if not pts:
            continue
        k = [p[0] for p in pts]
        m = np.array([p[1] for p in pts])
        h = np.nan_to_num(np.array([p[2] for p in pts]))
        label = a.upper() if s.experiment != "fig4" else a
        ax.plot(k, m, marker="o", label=label)
        ax.fill_between(k, np.maximum(m - h, 1e-9), m + h, alpha=0.2)
    ax.set_xlabel("number of goals")
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    ax.set_yscale("log")
    ax.set_ylabel("tasks learnt or inferred" if s.experiment == "fig3a" else "steps until optimal convergence")
    ax.set_title({"fig3a": "Figure 3(a): tasks within the step quota", "fig3b": "Figure 3(b): one task",
                  "fig4": "Figure 4: symmetry ablation (GOL)"}[s.experiment])
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None})
    write_atomic(path, buffer.getvalue())
    plt.close(fig)
    return True


def report(s: Settings, records: dict[str, dict], jobs_params: dict[str, dict], versions: dict[str, str],
           plot_name: str | None) -> str:
    """The markdown report of one experiment."""
    grouped = group(records, jobs_params)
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
    out += ["## The paper", "", PAPER[s.experiment], ""]
    out += ["## Parameters", "", "| setting | value |", "|---|---|"]
    for key, value in s.as_params().items():
        out.append(f"| {key} | {value} |")
    for key, value in versions.items():
        out.append(f"| {key} | {value} |")
    if s.experiment == "fig4":
        out += ["", "Variants: " + ", ".join(f"{k} = (termination {v[0]}, homogeneity {v[1]})"
                                             for k, v in VARIANTS.items())]
    return "\n".join(out) + "\n"
