"""The experimenter's keyboard marks: which lines are marks, and the reader that queues them."""

import io

import pytest

from ait import msgs
from services.trials.marks import LineReader, Mark, mark_from_line

E = msgs.trial_event_t


@pytest.mark.parametrize("line, mark", [
    ("g\n", Mark("g", E.EVENT_GRASP, "")),
    ("  D  slipped out  \n", Mark("d", E.EVENT_DROP, "slipped out")),
    ("t", Mark("t", E.EVENT_TRANSFER, "")),
    ("s", Mark("s", E.EVENT_SUCCESS, "")),
    ("f pushed it off the table", Mark("f", E.EVENT_FAILURE, "pushed it off the table")),
])
def test_a_key_and_an_optional_note_make_a_mark(line, mark):
    assert mark_from_line(line) == mark


@pytest.mark.parametrize("line", ["", "\n", "x", "grasp", "?"])
def test_anything_else_is_no_mark(line):
    assert mark_from_line(line) is None


def test_the_reader_queues_the_stream_lines_for_the_periodic_task_to_take():
    reader = LineReader(io.StringIO("g\nd slipped\n"))
    reader.thread.join(timeout=1.0)
    assert reader.lines() == ["g\n", "d slipped\n"] and reader.lines() == []


def test_a_stream_that_cannot_be_read_gives_no_marks():
    class Closed(io.StringIO):
        def __iter__(self):
            raise OSError("reading from stdin while output is captured")

    reader = LineReader(Closed())
    reader.thread.join(timeout=1.0)
    assert reader.lines() == []
