"""Top-down end-effector paths per object and mode, like the paper's Fig. 5.

The view is the paper's: the table from above, the robot at the bottom, the subject's left (+y) on
the left, so ARAT objects start on the left and go to the platform on the right.
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display on the rig's machines or in CI
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

from ait.study.recorder import Trial  # noqa: E402
from ait.study.tables import MODE_LABELS  # noqa: E402


def plot_trajectories(trials: list[tuple[dict, Trial]], path: Path, title: str) -> Path:
    """One panel per mode, every trial's x-y path in it, start and destination marked; PNG to ``path``."""
    modes = list(dict.fromkeys(record["mode"] for record, _ in trials))
    panels = [[(MODE_LABELS.get(mode, mode), [(r, t) for r, t in trials if r["mode"] == mode]) for mode in modes]]
    return _save(panels, path, title)


def plot_side_by_side(runs: dict[str, list[tuple[dict, Trial]]], path: Path, title: str) -> Path:
    """The same trials run several ways (``runs``: label -> trials, e.g. lockstep and real time): a
    row per mode, a column per way; PNG to ``path``."""
    modes = list(dict.fromkeys(record["mode"] for trials in runs.values() for record, _ in trials))
    panels = [[(f"{MODE_LABELS.get(mode, mode)}, {label}", [(r, t) for r, t in trials if r["mode"] == mode])
               for label, trials in runs.items()] for mode in modes]
    return _save(panels, path, title)


def _save(panels: list[list[tuple[str, list[tuple[dict, Trial]]]]], path: Path, title: str) -> Path:
    rows, columns = len(panels), len(panels[0])
    figure, axes = plt.subplots(rows, columns, figsize=(4.5 * columns, 4.5 * rows), squeeze=False, sharey=True)
    for row, ax_row in zip(panels, axes):
        for (label, trials), ax in zip(row, ax_row):
            _panel(ax, label, trials)
    for ax_row in axes:
        ax_row[0].set_ylabel("x (m)")
    figure.suptitle(f"{title}  (square: object at start, star: destination, dot: hand at start)", fontsize=9)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def _panel(ax, label: str, trials: list[tuple[dict, Trial]]) -> None:
    for record, trial in trials:
        line, = ax.plot(trial.position_m[:, 1], trial.position_m[:, 0], lw=1.0,
                        label=f"trial {record['trial'] + 1}: {record['outcome'].lower()}")
        if len(trial.position_m):
            ax.plot(trial.position_m[0, 1], trial.position_m[0, 0], "o", ms=4, color=line.get_color())
        if trial.object_start_m is not None:
            ax.plot(trial.object_start_m[1], trial.object_start_m[0], "s", ms=10, mfc="none", mec="k")
        if trial.destination_m is not None:
            ax.plot(trial.destination_m[1], trial.destination_m[0], "*", ms=14, mfc="none", mec="k")
    ax.set_title(label)
    ax.set_xlim(0.3, -0.8)  # +y (the subject's left) on the left
    ax.set_ylim(0.1, 0.9)
    ax.set_aspect("equal")
    ax.set_xlabel("y (m)")
    ax.grid(alpha=0.3)
    if trials:
        ax.legend(fontsize=7, loc="lower left")
