"""Pictures of failure regions (issue 23, point 3): the two reward axes that matter most, the others fixed at
the witness, the failure set shaded, the points outside Section 2's assumptions greyed, the witness marked.

The picture is drawn from the stored region formulas (:func:`.decide.holds_at` on a float grid): it shows
a condition, it decides nothing.  Equalities (tie regions, of lower dimension) are drawn as thin bands.
"""

from __future__ import annotations

from collections import Counter
from fractions import Fraction
from pathlib import Path

import numpy as np

from .decide import holds_at

#: Grid points per axis.
RESOLUTION = 241
#: Half-width of each axis around the witness.
SPAN = 3.0


def axes_that_matter(entry: dict, parameters: list[str]) -> tuple[str, str]:
    """The two parameters that appear in most atoms of the failure regions (ties: parameter order)."""
    counts: Counter = Counter()

    def walk(tree):
        if "atom" in tree:
            counts.update(tree["atom"][0].keys())
        for key in ("and", "or"):
            for t in tree.get(key, []):
                walk(t)
        if "not" in tree:
            walk(tree["not"])

    for tree in entry.get("region_trees", []):
        walk(tree)
    ranked = sorted(parameters, key=lambda n: (-counts[n], parameters.index(n)))
    ranked = [n for n in ranked if n in entry["witness"]]
    return ranked[0], ranked[1] if len(ranked) > 1 else ranked[0]


def draw(claim_id: str, record: dict, entry: dict, path: Path) -> Path | None:
    """Write the picture of ``entry``'s failure regions on ``record``'s dynamics to ``path`` (PNG)."""
    try:
        import matplotlib
    except ImportError:
        from .model import ParametricError

        raise ParametricError("the parametric reports' pictures need matplotlib: "
                              "pip install \"golemm-verify[parametric]\"") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    params = [p for p in record["parameters"] if p in entry["witness"]]
    if len(params) < 2 or not entry.get("region_trees"):
        return None
    x_name, y_name = axes_that_matter(entry, params)
    witness = {k: Fraction(v) for k, v in entry["witness"].items()}
    wx, wy = float(witness[x_name]), float(witness[y_name])
    xs = np.linspace(wx - SPAN, wx + SPAN, RESOLUTION)
    ys = np.linspace(wy - SPAN, wy + SPAN, RESOLUTION)
    gx, gy = np.meshgrid(xs, ys)
    point = {k: np.full(gx.shape, float(v)) for k, v in witness.items()}
    point[x_name], point[y_name] = gx, gy
    tol = 0.75 * (xs[1] - xs[0])
    fails = np.zeros(gx.shape, dtype=bool)
    for tree in entry["region_trees"]:
        fails |= np.asarray(holds_at(tree, point, tol), dtype=bool)
    valid = np.asarray(holds_at(record["assumptions"], point, tol), dtype=bool) if record.get("assumptions") \
        else np.ones(gx.shape, dtype=bool)
    image = np.where(~valid, 0.5, np.where(fails, 1.0, 0.0))
    fig, ax = plt.subplots(figsize=(5.2, 4.6), dpi=100)
    from matplotlib.colors import ListedColormap

    ax.imshow(image, origin="lower", extent=(xs[0], xs[-1], ys[0], ys[-1]), aspect="auto",
              cmap=ListedColormap(["#f4f4f4", "#bdbdbd", "#d7301f"]), vmin=0, vmax=1, interpolation="nearest")
    ax.plot([wx], [wy], marker="*", markersize=14, color="black", linestyle="none", label="witness")
    ax.set_xlabel(x_name)
    ax.set_ylabel(y_name)
    fixed = ", ".join(f"{k} = {v}" for k, v in entry["witness"].items() if k not in (x_name, y_name))
    ax.set_title(f"{claim_id}: fails (red), holds (white), breaks Section 2 (grey)", fontsize=8)
    fig.text(0.01, 0.01, f"{record['dynamics']}; fixed at the witness: {fixed}"[:150], fontsize=6, ha="left")
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", metadata={"Software": None})
    plt.close(fig)
    return path
