"""The evaluation's tables: rows of scored runs -> ``table.md`` / ``table.csv`` and their figures.

Runs that differ only in their seed (or k-fold fold) form one row: mean +- std over them, with the
seeds and the config hash listed; the best mean in each metric column is in bold. Emotion runs and
forecasting runs get a table each, one section per dataset (a transfer set's rows after its
dataset's own); forecasting rows also give ``horizon_<data>.png`` (error against horizon per
method); emotion rows give ``confusion_<row>.png`` (counts summed over the row's runs, linked from
table.md).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from ewarenet.data.skeleton import EMOTIONS
from ewarenet.training.evaluation.emotion import confusion_from_text, confusion_text

# metric columns, in table order, and whether higher is better
EMOTION_METRICS = {
    "emotion_acc": True, "emotion_balanced_acc": True, "view_acc": True, "view_acc_random": True,
    "emotion_recall_happy": True, "emotion_recall_sad": True, "emotion_recall_angry": True,
    "emotion_recall_neutral": True,
}
FORECAST_HORIZONS = (5, 10, 15, 30)
FORECAST_METRICS = {**{f"mpjpe@{h}": False for h in FORECAST_HORIZONS}, "mpjpe": False,
                    **{f"rr_mpjpe@{h}": False for h in (10, 30)}, "rr_mpjpe": False, "mse": False,
                    "ade": False, "fde": False}
METRICS = {**EMOTION_METRICS, **FORECAST_METRICS}
WINDOW_PREFIX = "emotion_acc@"      # + L: emotion accuracy on L-frame windows (evaluate window_lengths)



def aggregate(rows: list[dict]) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    metrics = [m for m in METRICS if m in df.columns] + window_columns(df.columns)
    keys = ["kind", "data", "scored_on", "scored_from", "model", "experiment", "config_hash", "split"]
    df["experiment"] = df["experiment"].fillna("-")
    # rows scored on another set than they trained on (transfer) say so; the others on their own data
    df["scored_on"] = df["scored_on"].fillna(df["data"]) if "scored_on" in df else df["data"]
    df["scored_from"] = df["scored_from"].fillna("-") if "scored_from" in df else "-"
    out = []
    for key, g in df.groupby(keys, sort=True, dropna=False):
        r = dict(zip(keys, key))
        r["n"] = len(g)
        r["seeds"] = " ".join(str(s) for s in sorted(g["seed"]))
        folds = sorted(int(f) for f in g["fold"].dropna())
        r["folds"] = " ".join(map(str, folds)) if folds else None
        r["selected_on_reported_split"] = bool(g["selected_on_reported_split"].any())
        for m in metrics:
            v = g[m].dropna().to_numpy(dtype=float)
            if len(v):
                r[f"{m}_mean"] = float(v.mean())
                r[f"{m}_std"] = float(v.std(ddof=1)) if len(v) > 1 else 0.0
        if "mpjpe_per_step" in g and g["mpjpe_per_step"].notna().all():
            curves = np.array([[float(x) for x in c.split()] for c in g["mpjpe_per_step"]])
            r["mpjpe_per_step"] = " ".join(f"{v:.5f}" for v in curves.mean(0))
        if "confusion" in g and g["confusion"].notna().all():       # summed over the row's runs
            r["confusion"] = confusion_text(sum(confusion_from_text(c) for c in g["confusion"]))
        out.append(r)
    return pd.DataFrame(out)


def _section(table: pd.DataFrame, metrics: dict, scale, fmt: str, keep_empty: bool = False) -> list[str]:
    """``scale``: a number, or a function of the metric name giving one. ``keep_empty``: a metric of the
    table with no value in this section keeps its column ('-'), so sections line up."""
    cols = [m for m in metrics if f"{m}_mean" in table.columns and (keep_empty or table[f"{m}_mean"].notna().any())]
    head = ["model", "experiment", "split", *cols, "n", "seeds", "config"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    best = {m: (table[f"{m}_mean"].max() if metrics[m] else table[f"{m}_mean"].min()) for m in cols}  # NaN: none
    for _, r in table.iterrows():
        split = str(r["split"]) + (" †" if r["selected_on_reported_split"] else "")
        cells = [str(r["model"]), str(r["experiment"]), split]
        for m in cols:
            if pd.isna(r.get(f"{m}_mean")):
                cells.append("-")
                continue
            k = scale(m) if callable(scale) else scale
            s = f"{k * r[f'{m}_mean']:{fmt}} ± {k * r[f'{m}_std']:{fmt}}"
            cells.append(f"**{s}**" if len(table) > 1 and np.isclose(r[f"{m}_mean"], best[m]) else s)
        seeds = str(r["seeds"]) + (f"; folds {r['folds']}" if isinstance(r.get("folds"), str) else "")
        cells += [str(r["n"]), seeds, f"`{r['config_hash']}`"]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _sections(table: pd.DataFrame):
    """(kind, data, scored_on, scored_from, split) groups: each dataset's own rows before its transfer rows."""
    groups = table.groupby(["kind", "data", "scored_on", "scored_from", "split"], sort=True)
    return sorted(groups, key=lambda kg: (kg[0][0], kg[0][1], kg[0][2] != kg[0][1], *kg[0][2:]))


def to_markdown(table: pd.DataFrame, notes=()) -> str:
    """``notes``: lines said after the table (what could not be scored, and why)."""
    lines = []
    for (kind, data, scored_on, scored_from, split), t in _sections(table):
        if scored_on != data:
            lines += [f"## trained on {data} → scored on {scored_on} ({kind}; {scored_from})", ""]
        else:
            lines += [f"## {data} ({kind}, {split} split)", ""]
        if kind == "emotion":
            lines += _section(t, EMOTION_METRICS, 100.0, ".1f", keep_empty=True)
            lines += ["", "Percentages."]
            lines += _window_section(t) + _confusion_links(t)
        else:
            lines += _section(t.sort_values("mpjpe_mean"), FORECAST_METRICS,
                              lambda m: 1e6 if m.startswith("mse") else 1e3, ".1f")
            lines += ["", "Errors x 1000 and mse x 10^6 in the data's units: millimetres and mm^2 for 3D data in "
                      "metres (thousandths of a pixel for 2D data). mpjpe@k = mean per-joint l2 error at future "
                      "frame k, the paper's 'MSE', in the global frame (trajectory error included); "
                      "mpjpe = over all future frames; rr_mpjpe = root-relative mpjpe (each pose's root "
                      "subtracted, 15 non-root joints, as the Human3.6M literature reports pose error); "
                      "mse = squared l2 error per joint (C times the per-coordinate MSE); "
                      "ade / fde = root trajectory. Free-running decoding."]
        lines.append("")
    lines.append("Mean ± sample std over seeds and k-fold folds (0 with one run); bold = best mean per column. "
                 "Each checkpoint was chosen on validation only.")
    if table["selected_on_reported_split"].any():
        lines.append("† reported on validation, the split its checkpoint was selected on (split=paper, the "
                     "published protocol, or evaluate split=val): optimistic, not comparable with test-split rows.")
    if (table["scored_on"] != table["data"]).any():
        lines.append("trained on X → scored on Y: each checkpoint (chosen on X's validation split) scored on every "
                     "labelled gait of Y, a set it never trained on: no split, each gait seen from the run's fixed "
                     "view angles (ProxEmo's four by default) as its test split was. '-' = Y has no gait of that class; "
                     "balanced accuracy is then the mean recall over the classes Y has.")
    if notes:
        lines += ["", "Not scored:", *[f"- {n}" for n in notes]]
    return "\n".join(lines) + "\n"


def window_columns(columns) -> list[str]:
    """The acc@L columns present (``window_lengths``), shortest window first."""
    cols = [c for c in columns if str(c).startswith(WINDOW_PREFIX) and not str(c).endswith(("_mean", "_std"))]
    return sorted(cols, key=lambda c: int(c[len(WINDOW_PREFIX):]))


def _window_section(t: pd.DataFrame) -> list[str]:
    cols = [c[:-len("_mean")] for c in t.columns if c.startswith(WINDOW_PREFIX) and c.endswith("_mean")
            and t[c].notna().any()]
    if not cols:
        return []
    cols = window_columns(cols)
    return ["", "Emotion accuracy against window length: emotion_acc@L = on the first L frames of each gait "
            "of the same split (as the data module holds it; the model loops it to its gait_length), percentages.",
            "", *_section(t, dict.fromkeys(cols, True), 100.0, ".1f")]


def confusion_file(r) -> str:
    """The picture of an aggregated row's confusion matrix (unique per row of one table)."""
    parts = [r["data"], *([f"on_{r['scored_on']}"] if r["scored_on"] != r["data"] else []), r["model"],
             r["experiment"], r["split"], r["config_hash"]]
    return "confusion_" + re.sub(r"[^A-Za-z0-9_.-]+", "-", "_".join(str(p) for p in parts)) + ".png"


def _confusion_links(t: pd.DataFrame) -> list[str]:
    if "confusion" not in t or not t["confusion"].notna().any():
        return []
    links = [f"[{r['model']}{'' if r['experiment'] == '-' else ' (' + str(r['experiment']) + ')'}]"
             f"({confusion_file(r)})" for _, r in t.iterrows() if isinstance(r["confusion"], str)]
    return ["", "Confusion matrices (rows true, columns predicted; counts summed over each row's runs): "
            + ", ".join(links)]


def confusion_pictures(table: pd.DataFrame, out: Path) -> list[Path]:
    """One PNG per emotion row with a confusion matrix (the files ``to_markdown`` links)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ewarenet.training.plots import confusion_figure

    paths = []
    if "confusion" not in table:
        return paths
    for _, r in table[table["confusion"].notna()].iterrows():
        on = f" → {r['scored_on']}" if r["scored_on"] != r["data"] else ""
        title = f"{r['model']} on {r['data']}{on} ({r['split']}; {r['n']} run{'s' if r['n'] > 1 else ''})"
        fig = confusion_figure(confusion_from_text(r["confusion"]), EMOTIONS, title=title)
        path = out / confusion_file(r)
        fig.savefig(path)
        plt.close(fig)
        paths.append(path)
    return paths


def horizon_plots(table: pd.DataFrame, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    if "mpjpe_per_step" not in table:
        return paths
    for data, t in table[table["kind"] == "forecast"].groupby("data"):
        fig, ax = plt.subplots(figsize=(5, 3.5), dpi=100)
        for _, r in t.iterrows():
            curve = [float(x) for x in str(r["mpjpe_per_step"]).split()]
            ax.plot(range(1, len(curve) + 1), curve, label=str(r["model"]))
        ax.set_xlabel("future frame")
        ax.set_ylabel("mpjpe (data units)")
        ax.set_title(f"{data}: error against horizon")
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = out / f"horizon_{data}.png"
        fig.savefig(path)
        plt.close(fig)
        paths.append(path)
    return paths


def write_tables(rows: list[dict], notes: list[str], out: Path) -> tuple[pd.DataFrame, str]:
    """``runs.csv`` (one line per scored run), ``table.csv``, ``table.md`` and the figures into ``out``:
    (the aggregated table, its markdown)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(out / "runs.csv", index=False)
    table = aggregate(rows)
    table.to_csv(out / "table.csv", index=False)
    md = to_markdown(table, notes)
    (out / "table.md").write_text(md)
    horizon_plots(table, out)
    confusion_pictures(table, out)
    return table, md
