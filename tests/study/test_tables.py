"""The summary tables, from hand-made records, in the paper's layouts."""

from ait.study.tables import box_and_blocks_table, object_table, summary_table


def record(mode, success, completion=None, grasp=None, drops=0, transfers=0, obj="cube_50mm",
           protocol="arat", path=1.0, submovements=10, outcome=None, detail=""):
    return {"protocol": protocol, "subject": 1, "mode": mode, "object": obj, "trial": 0, "seed": 0,
            "outcome": outcome or ("SUCCESS" if success else "TIMEOUT"), "detail": detail,
            "success": success, "completion_s": completion, "first_grasp_s": grasp, "drops": drops,
            "transfers": transfers, "path_length_m": path, "submovements": submovements}


def rows(table: str) -> list[list[str]]:
    return [[cell.strip() for cell in line.strip("|").split("|")] for line in table.splitlines()[2:]]


def test_arat_row_has_each_measure_per_mode_and_a_dash_without_successes():
    records = [record("ait", True, 7.0, 4.0), record("ait", True, 9.0, 5.0, drops=1),
               record("ait", False, None, 6.0, drops=2, path=2.0, submovements=16),
               record("dc", False, None, 19.0, drops=3), record("dc", False), record("dc", False)]
    table = object_table(records)
    assert table.splitlines()[0].startswith("| Subject | Object | Success AIT | Success DC |")
    assert rows(table) == [["Subject 1", "cube_50mm", "2/3 (67 %)", "0/3 (0 %)", "8.0 / 8.0 s", "-",
                            "5.0 s (3/3)", "19.0 s (1/3)", "1", "1", "1.33 m / 12.0", "1.00 m / 10.0"]]


def test_box_and_blocks_averages_the_papers_transfers():
    ait, dc = (7, 2, 6, 4, 7), (4, 6, 2, 1, 0)  # Table II, subject 1: averages 5.2 and 2.6
    records = [record("ait", False, transfers=n, protocol="box_and_blocks", obj="block") for n in ait] + \
              [record("dc", False, transfers=n, protocol="box_and_blocks", obj="block") for n in dc]
    table = rows(box_and_blocks_table(records))
    assert [row[2:4] for row in table[:5]] == [[str(a), str(d)] for a, d in zip(ait, dc)]
    assert table[-1][:4] == ["**Subject 1**", "**Average**", "**5.2**", "**2.6**"]


def test_multi_object_totals_successes_over_both_blocks():
    records = [record("ait", i % 9 != 0, 10.0, 8.0, obj=obj, protocol="multi_object")
               for obj in ("block_yellow", "block_wood") for i in range(18)]
    table = rows(object_table(records))
    assert [row[1] for row in table] == ["block_yellow", "block_wood", "**all**"]
    assert table[-1][2] == "**32/36 (89 %)**"


def test_summary_says_how_the_trials_ended_and_why_they_failed():
    records = [record("ait", True, 9.0), record("ait", False, outcome="FAILURE", detail="out of reach"),
               record("dc", False)]
    assert "- AIT: 1 success, 1 failure (failures: out of reach)\n- DC: 1 timeout" in summary_table(records)


def test_summary_says_what_the_effort_proxy_is():
    assert "cannot rate difficulty" in summary_table([record("dc", False)])
    assert summary_table([]) == ""
