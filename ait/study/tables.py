"""The study's summary in the layout of the paper's tables, as Markdown.

ARAT (Table I): per subject and object, each measure once per mode side by side. Box and Blocks
(Table II): transfers per trial per mode and their average. Multi-object: the indicated block lifted
k of n times. The difficulty rating's column holds the effort proxy (:data:`.records.EFFORT_NOTE`).
"""

from collections.abc import Callable, Iterable
from statistics import mean, median

from ait.study.records import EFFORT_NOTE

MODE_LABELS = {"ait": "AIT", "dc": "DC"}


def summary_table(records: list[dict]) -> str:
    """Markdown for a study's records (one protocol); "" without records."""
    if not records:
        return ""
    protocol = records[0]["protocol"]
    table = box_and_blocks_table if protocol == "box_and_blocks" else object_table
    return f"{table(records)}\n\n{endings(records)}\n\n_{EFFORT_NOTE}._\n"


def object_table(records: list[dict]) -> str:
    """Table I's layout: one row per subject and object, each measure per mode."""
    modes = _ordered(record["mode"] for record in records)
    measures: list[tuple[str, Callable[[list[dict]], str]]] = [
        ("Success", success_rate), ("Completion (mean / median)", completion_time),
        ("Time to grasp", time_to_grasp), ("Drops", drops), ("Effort (path / sub-mvts)", effort)]
    header = ["Subject", "Object"] + [f"{name} {MODE_LABELS.get(mode, mode)}" for name, _ in measures
                                      for mode in modes]
    rows = []
    for subject in _ordered(record["subject"] for record in records):
        for obj in _ordered(record["object"] for record in records if record["subject"] == subject):
            group = [record for record in records if record["subject"] == subject and record["object"] == obj]
            rows.append([f"Subject {subject}", obj] + [measure(_of_mode(group, mode)) for _, measure in measures
                                                       for mode in modes])
    if len(rows) > 1 and records[0]["protocol"] == "multi_object":
        rows.append(["**All**", "**all**"] + [f"**{measure(_of_mode(records, mode))}**" for _, measure in measures
                                              for mode in modes])
    return markdown(header, rows)


def box_and_blocks_table(records: list[dict]) -> str:
    """Table II's layout: transfers and effort of every trial per mode, then the average."""
    modes = _ordered(record["mode"] for record in records)
    labels = [MODE_LABELS.get(mode, mode) for mode in modes]
    header = ["Subject", "Trial"] + [f"Transfers {label}" for label in labels] + [f"Effort {label}"
                                                                                for label in labels]
    rows = []
    for subject in _ordered(record["subject"] for record in records):
        mine = [record for record in records if record["subject"] == subject]
        per_mode = [_of_mode(mine, mode) for mode in modes]
        for index in range(max(len(trials) for trials in per_mode)):
            picked = [trials[index:index + 1] for trials in per_mode]
            rows.append([f"Subject {subject}", str(index + 1)] + [_number(t[0]["transfers"]) if t else "-"
                                                                  for t in picked] + [effort(t) for t in picked])
        rows.append([f"**Subject {subject}**", "**Average**"]
                    + [f"**{_mean_or_dash([r['transfers'] for r in trials])}**" for trials in per_mode]
                    + [f"**{effort(trials)}**" for trials in per_mode])
    return markdown(header, rows)


def endings(records: list[dict]) -> str:
    """How the trials of each mode ended, with the experimenter's reasons for failures: a success rate
    alone does not say whether the subject or the rig failed."""
    lines = []
    for mode in _ordered(record["mode"] for record in records):
        mine = _of_mode(records, mode)
        counts = ", ".join(f"{sum(r['outcome'] == outcome for r in mine)} {outcome.lower()}"
                           for outcome in _ordered(r["outcome"] for r in mine))
        reasons = "; ".join(r["detail"] for r in mine if r["outcome"] == "FAILURE" and r["detail"])
        lines.append(f"- {MODE_LABELS.get(mode, mode)}: {counts}" + (f" (failures: {reasons})" if reasons else ""))
    return "Endings:\n" + "\n".join(lines)


# --- one cell each ----------------------------------------------------------------------------------

def success_rate(records: list[dict]) -> str:
    """k/n and the percentage, as the paper gives it (multi-object: 32/36)."""
    if not records:
        return "-"
    k = sum(record["success"] for record in records)
    return f"{k}/{len(records)} ({100 * k / len(records):.0f} %)"


def completion_time(records: list[dict]) -> str:
    """Mean / median completion of the successes; "-" without one, as in the paper's DC column."""
    times = [record["completion_s"] for record in records if record["success"]]
    return f"{mean(times):.1f} / {median(times):.1f} s" if times else "-"


def time_to_grasp(records: list[dict]) -> str:
    """Mean time to the first grasp over the trials with one (how many, of all)."""
    times = [record["first_grasp_s"] for record in records if record["first_grasp_s"] is not None]
    return f"{mean(times):.1f} s ({len(times)}/{len(records)})" if times else "-"


def drops(records: list[dict]) -> str:
    return _mean_or_dash([record["drops"] for record in records])


def effort(records: list[dict]) -> str:
    """Mean path length and sub-movements per trial."""
    if not records:
        return "-"
    return (f"{mean(record['path_length_m'] for record in records):.2f} m / "
            f"{mean(record['submovements'] for record in records):.1f}")


# --- helpers -----------------------------------------------------------------------------------------

def markdown(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(row) + " |" for row in rows])


def _mean_or_dash(values: list[float]) -> str:
    return _number(mean(values)) if values else "-"


def _number(value: float) -> str:
    return f"{value:.2f}".rstrip("0").rstrip(".")


def _of_mode(records: list[dict], mode: str) -> list[dict]:
    return [record for record in records if record["mode"] == mode]


def _ordered(values: Iterable) -> list:
    """Distinct values in first-seen order (the study's order of modes, subjects and objects)."""
    return list(dict.fromkeys(values))
