"""The notebook-output rules (tests/notebook_outputs.py) on made-up outputs."""

from tests.notebook_outputs import FEEDBACK_MIME, problems

IMG = {"image/png": "iVBOR...", "text/html": '<img src="data:..." alt="a graph of 3 agents"/>',
       "text/plain": "a graph of 3 agents"}


def out(data, kind="display_data"):
    return {"output_type": kind, "data": data}


def test_a_picture_with_alt_text_passes():
    assert problems([(3, ["figure"], [out(IMG)])]) == []


def test_a_bare_figure_repr_fails():
    found = problems([(5, [], [out({"text/plain": "<Figure size 864x288 with 3 Axes>"})])])
    assert found == ["cell 5: shows the text '<Figure size 864x288 with 3 Axes>' instead of a "
                     "picture"]


def test_a_figure_cell_without_an_image_fails():
    assert problems([(2, ["figure"], [out({"text/plain": "ok"})])]) == [
        "cell 2: tagged 'figure' but shows no image/png"]


def test_an_image_without_alt_text_fails():
    assert problems([(1, [], [out({"image/png": "x", "text/plain": "x"})])]) == [
        "cell 1: an image without alternative text"]


def test_a_printed_traceback_fails():
    stream = {"output_type": "stream", "name": "stderr",
              "text": "Traceback (most recent call last):\n  ...\nValueError: x\n"}
    assert problems([(7, [], [stream])]) == ["cell 7: printed a traceback"]


def test_a_failing_exercise_check_fails_unless_it_shows_a_slip():
    wrong = out({FEEDBACK_MIME: {"exercise": "01.1", "holds": False}, "text/plain": "✘"})
    before = [(7, ["answer"], []), (8, ["solution"], [])]
    assert problems([*before, (9, [], [wrong])]) == [
        "cell 9: the check of exercise '01.1' fails on the worked solution"]
    assert problems([*before, (9, ["slip"], [wrong])]) == []


# ------------------------------------------------------------------ exercises
def verdict(number, holds=True, answers=()):
    data = {FEEDBACK_MIME: {"exercise": number, "holds": holds, "answer_text": list(answers)},
            "text/plain": "Exercise ...: ✔ correct"}
    return out(data)


def printed(text):
    return {"output_type": "stream", "name": "stdout", "text": text}


def exercise_cells(before, answers, number="05.1"):
    """A lesson: cells that print ``before``, then answer, solution and check cells."""
    return [(0, [], [printed(before)]), (1, ["answer"], []), (2, ["solution"], []),
            (3, [], [verdict(number, answers=answers)])]


def test_an_exercise_with_its_answer_solution_and_check_cells_passes():
    assert problems(exercise_cells("the exact margin is 0.4125", ["0.37", "0.369"])) == []


def test_an_answer_printed_before_the_answer_cell_fails():
    found = problems(exercise_cells("margins 0.3712 and 0.3691", ["0.37", "0.369"]))
    assert found == [
        "cell 3: the answer of exercise '05.1' ('0.37') is on the page before its answer cell "
        "1: cell 0 shows it",
        "cell 3: the answer of exercise '05.1' ('0.369') is on the page before its answer "
        "cell 1: cell 0 shows it"]


def test_answers_are_found_in_html_and_across_white_space_but_not_inside_other_numbers():
    matrix = "[[ 0  0  0]\n [-1  2 -1]\n [ 0 -1  1]]"
    html = out({"text/html": "<pre>[[ 0  0  0]\n  [-1  2 -1]\n  [ 0 -1  1]]</pre>",
                "text/plain": "L"})
    cells = [(0, [], [html]), *exercise_cells("", [matrix])[1:]]
    assert len(problems(cells)) == 1
    assert problems(exercise_cells("the edge 10.37", ["0.37"])) == []     # another number
    assert problems(exercise_cells("gaps -0.37 and 0.3751", ["0.37"])) == []
    assert problems(exercise_cells("a bound of 0.3749", ["0.37"])) != []  # rounds to 0.37
    assert problems(exercise_cells("edges [(2, 1), (3, 2)]", ["[(2, 1), (3, 2)]"])) != []


def test_an_answer_shown_after_the_answer_cell_is_allowed():
    cells = [(0, ["answer"], []), (1, [], [printed("0.369")]), (2, ["solution"], []),
             (3, [], [verdict("05.1", answers=["0.369"])])]
    assert problems(cells) == []


def test_only_the_latest_answer_cell_counts_and_failing_or_slip_checks_are_not_searched():
    cells = [(0, ["answer"], []), (1, ["solution"], []),
             (2, [], [verdict("05.1", answers=["0.369"])]),
             (3, [], [printed("0.369")]), (4, ["answer"], []), (5, ["solution"], []),
             (6, [], [verdict("05.2", answers=["0.369"])])]
    assert problems(cells) == ["cell 6: the answer of exercise '05.2' ('0.369') is on the page "
                               "before its answer cell 4: cell 3 shows it"]
    slip = [(0, [], [printed("0.369")]), (1, ["answer"], []), (2, ["solution"], []),
            (3, ["slip"], [verdict("05.1", holds=False, answers=["0.369"])])]
    assert problems(slip) == []


def test_a_check_without_answer_or_solution_cells_fails():
    assert problems([(0, [], [verdict("01.1")])]) == [
        "cell 0: the check of exercise '01.1' has no cell tagged 'answer' before it"]
    assert problems([(0, ["answer"], []), (1, [], [verdict("01.1")])]) == [
        "cell 1: exercise '01.1' has no cell tagged 'solution' between its answer cell and "
        "its check"]
