"""Plots of a tasc run in the style of the RoSta study's Fig. 4 and Fig. 5.

Fig. 4: the true outputs z (solid) converging to their references y_d (dashed).
Fig. 5: the cart coordinates x_r, y_r, psi_r (solid) and their references (dashed).

Used by `tasc run` (after the loop, never inside it) and importable from Python:

    from tasc.plotting import plot_run, plot_result
    plot_run("out/run/run.csv", "out/run")      # a run.csv written by `tasc run`
    plot_result(tasc.run("rosta"), "out/py")    # a tasc.RunResult from Python

Command line: python3 plotting.py RUN.csv OUT_DIR [--task NAME]
"""

import argparse
import csv
import os
import sys


def read_run(path):
    """Returns (columns, dict name -> list of floats) of a run.csv."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file")
    header = rows[0]
    data = {name: [] for name in header}
    for lineno, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ValueError(f"{path}:{lineno}: {len(row)} fields, header has {len(header)}")
        for name, value in zip(header, row):
            data[name].append(float(value))
    return header, data


def _outputs(header):
    return [c for c in header if c + ".ref" in header and c + ".valid" in header]


def _groups(outputs):
    """Groups outputs for subplots: cart coordinates apart (Fig. 5), the rest by kind."""
    kinds = {"force": [], "torque": [], "image": [], "range": [], "other": []}
    cart = []
    for name in outputs:
        leaf = name.split(".")[-1]
        if leaf in ("x_r", "y_r", "psi_r"):
            cart.append(name)
        elif leaf.startswith("force"):
            kinds["force"].append(name)
        elif leaf.startswith("torque"):
            kinds["torque"].append(name)
        elif leaf in ("u", "v"):
            kinds["image"].append(name)
        elif leaf == "range":
            kinds["range"].append(name)
        else:
            kinds["other"].append(name)
    return {k: v for k, v in kinds.items() if v}, cart


_TITLES = {
    "force": "axial force (N)",
    "torque": "alignment torques (N m)",
    "image": "image coordinates (normalised)",
    "range": "laser range (m)",
    "other": "other outputs",
}


def plot_run(csv_path, out_dir, task=None):
    """Draws the plots of a run.csv; returns the files made."""
    header, data = read_run(csv_path)
    return plot_series(header, data, out_dir, task)


def plot_result(result, out_dir, task=None):
    """Draws the plots of a tasc.RunResult (tasc.run); returns the files made."""
    header = list(result.columns)
    data = {name: [float(v) for v in result.data[:, k]] for k, name in enumerate(header)}
    os.makedirs(out_dir, exist_ok=True)
    return plot_series(header, data, out_dir, task or result.task)


def plot_series(header, data, out_dir, task=None):
    """Draws Fig. 4 (outputs) and Fig. 5 (cart) from columns `header` and data name -> values."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = data["t"]
    kinds, cart = _groups(_outputs(header))
    title = f"tasc run{': ' + task if task else ''}"
    made = []

    n = len(kinds)
    if n:
        cols = 2 if n > 1 else 1
        rows = (n + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 3.2 * rows), squeeze=False)
        for ax, (kind, names) in zip(axes.flat, kinds.items()):
            for i, name in enumerate(names):
                color = f"C{i}"
                # Samples the sensor could not see are gaps, not zeros.
                seen = [v if ok > 0.5 else float("nan") for v, ok in zip(data[name], data[name + ".valid"])]
                ax.plot(t, seen, color=color, label=name)
                ax.plot(t, data[name + ".ref"], color=color, linestyle="--", linewidth=1)
            ax.set_title(_TITLES[kind])
            ax.set_xlabel("t (s)")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, loc="best")
        for ax in list(axes.flat)[n:]:
            ax.axis("off")
        fig.suptitle(f"{title} - true outputs z (solid) and references y_d (dashed)")
        fig.tight_layout()
        path = os.path.join(out_dir, "fig4_outputs.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        made.append(path)

    if cart:
        fig, axes = plt.subplots(len(cart), 1, figsize=(7, 2.4 * len(cart)), squeeze=False, sharex=True)
        for ax, name in zip(axes.flat, cart):
            ax.plot(t, data[name], color="C0", label=name)
            ax.plot(t, data[name + ".ref"], color="C0", linestyle="--", linewidth=1, label="reference")
            ax.set_ylabel(name.split(".")[-1])
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, loc="best")
        axes.flat[-1].set_xlabel("t (s)")
        fig.suptitle(f"{title} - cart coordinates (solid) and references (dashed)")
        fig.tight_layout()
        path = os.path.join(out_dir, "fig5_cart.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        made.append(path)
    return made


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("csv")
    p.add_argument("out_dir")
    p.add_argument("--task")
    a = p.parse_args(argv)
    try:
        made = plot_run(a.csv, a.out_dir, a.task)
    except (OSError, ValueError) as e:
        print(f"plotting: {e}", file=sys.stderr)
        return 1
    for m in made:
        print(m)
    return 0


if __name__ == "__main__":
    sys.exit(main())
