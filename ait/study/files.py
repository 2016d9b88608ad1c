"""What a study leaves in its folder: the records (JSON lines and CSV), the summary table
(Markdown), the top-down paths per object (PNG) and the rig config every block was built on (YAML,
which ``ait study --config`` takes back)."""

import csv
import json
from pathlib import Path

from ait.rig.config import RigConfig
from ait.study.plots import plot_trajectories
from ait.study.runner import StudyResult
from ait.study.tables import summary_table


def write_records(records: list[dict], folder: Path) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    jsonl, table = folder / "records.jsonl", folder / "records.csv"
    jsonl.write_text("".join(json.dumps(record) + "\n" for record in records))
    with table.open("w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(records[0]) if records else [])
        writer.writeheader()
        writer.writerows({key: "" if value is None else value for key, value in record.items()}
                         for record in records)
    return [jsonl, table]


def write_study(result: StudyResult, folder: Path, title: str, rig: RigConfig) -> list[Path]:
    """Every file of the study; the table is also what the command prints."""
    paths = write_records(result.records, folder)
    config = folder / "rig.yaml"
    config.write_text(rig.to_yaml())
    paths.append(config)
    summary = folder / "summary.md"
    summary.write_text(f"# {title}\n\n{summary_table(result.records)}")
    paths.append(summary)
    pairs = list(zip(result.records, result.trials))
    for obj in dict.fromkeys(record["object"] for record in result.records):
        paths.append(plot_trajectories([(r, t) for r, t in pairs if r["object"] == obj],
                                       folder / f"trajectories_{obj}.png", f"{title}: {obj}"))
    return paths
