"""The exercise template: scores, statuses, evidence, readers and answer renderings."""

import json

import numpy as np
import pytest

from lessonlib.teach import exercises
from lessonlib.teach.exercises import _template as t
from lessonlib.verdict import MIME


@pytest.fixture
def check():
    @t.exercise("98.3", "twice a number", max_score=3)
    def check_twice(x, answer):
        got = t.number(answer, "number")
        if np.isclose(got, 2 * x):
            return t.Mark(3, "right.", got)
        if np.isclose(got, x):
            return t.Mark(1, "you forgot the factor 2")
        return t.Mark(0, "no")

    yield check_twice
    t.REGISTRY.pop("98.3")


def test_a_full_mark_is_correct_with_the_answer_rendered(check):
    v = check(0.6173, 1.2346)
    assert (v.status, v.holds, bool(v)) == ("correct", True, True)
    assert v.subject == "Exercise 98.3: twice a number"
    assert v.sentence == "right. (3/3 points)"
    assert v.evidence == {"exercise": "98.3", "score": 3, "max_score": 3,
                          "answer_text": ["1.2", "1.23", "1.235"]}
    data = v._repr_mimebundle_()[MIME]
    assert json.loads(json.dumps(data))["answer_text"] == ["1.2", "1.23", "1.235"]


def test_partial_credit_is_not_yet_and_shows_no_answer(check):
    v = check(0.6173, 0.6173)
    assert (v.status, v.holds) == ("not yet", False)
    assert v.evidence["score"] == 1 and v.evidence["answer_text"] == []
    assert v.sentence == "you forgot the factor 2 (1/3 points)"


def test_an_unusable_answer_scores_zero_and_never_raises(check):
    for answer, words in ((None, "no answer yet"), ("x", "single number"),
                          (float("nan"), "not finite")):
        v = check(1.0, answer)
        assert v.status == "not yet" and v.evidence["score"] == 0 and words in v.sentence


def test_symbols_keep_their_case():
    @t.exercise("98.4", "case")
    def check_case(answer):
        return t.Mark(0, "r is the number of edges; z(t) the relative state")

    try:
        assert check_case(None).sentence.startswith("r is the number of edges; z(t)")
    finally:
        t.REGISTRY.pop("98.4")


def test_numbers_and_scores_are_validated():
    with pytest.raises(ValueError, match=r"04\.2"):
        t.exercise("4.2", "bad number")
    with pytest.raises(ValueError, match="max_score"):
        t.exercise("98.5", "bad score", max_score=0)


def test_every_lesson_has_exercises_numbered_in_order():
    numbers = [e.number for e in exercises.catalogue()]
    lessons = sorted({n[:2] for n in numbers})
    assert lessons == ["00", "01", "02", "03", "04", "05", "06", "07"]
    for lesson in lessons:
        ks = [int(n[3:]) for n in numbers if n[:2] == lesson]
        assert ks == list(range(1, len(ks) + 1)), (lesson, ks)
    assert all(e.max_score >= 1 for e in exercises.catalogue())


@pytest.mark.parametrize("answer, texts", [
    (0.36912, ["0.37", "0.369", "0.3691"]),
    (-2.5e-3, ["-0.0025", "-0.00250", "-0.002500"]),
    (0.598, ["0.60", "0.598", "0.5980"]),
    (12, ["12", "12.0", "12.00"]),
    (3, []),
    (True, []),
    (len, []),
    ([(2, 1), (3, 4)], ["[(2, 1), (3, 4)]", "(2, 1), (3, 4)"]),
    (["b_name", "a_name"], ["['a_name', 'b_name']", "a_name, b_name"]),
    (np.array([1, 3]), ["[1, 3]", "[1 3]", "[1. 3.]"]),
    (np.array([0.25, 0.5]), ["[0.25, 0.5]", "[0.25 0.5 ]", "0.25", "0.250", "0.2500", "0.50",
                             "0.500", "0.5000"]),
    (1 + 2j, ["1+2j"]),
])
def test_renderings(answer, texts):
    assert t.renderings(answer) == texts


def test_readers():
    with pytest.raises(t.Hint, match="shape"):
        t.matrix([[1, 2]], (2, 2), "matrix")
    with pytest.raises(t.Hint, match="ragged"):
        t.matrix([[1, 2], [3]], (2, 2), "matrix")
    assert t.labels([1.0, 2], "agents") == [1, 2]
    with pytest.raises(t.Hint, match="whole numbers"):
        t.labels([1.5], "agents")
    with pytest.raises(t.Hint, match="not a single string"):
        t.names("a", ["a", "b"], "names")
    with pytest.raises(t.Hint, match=r"\['c'\] are not names"):
        t.names(["c"], ["a", "b"], "names")
    with pytest.raises(t.Hint, match="ZeroDivisionError"):
        t.call(lambda: 1 / 0)
    with pytest.raises(t.Hint, match="function"):
        t.function(3.0, "formula")
