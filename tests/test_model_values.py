"""The frozen model values check themselves at construction, not only when a file is loaded."""

from __future__ import annotations

import math

import pytest

from mortplan.errors import InputError, InstanceError, PlanFormatError
from mortplan.model.geometry import Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.plan import Move, PlanResult, Status

CUBE = Shape.make_box(1, 1, 1)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: Shape.make_box(-1, 0, 0), "box: expected 3 positive sizes"),
        (lambda: Shape.make_box(1, 1, math.nan), "box: expected 3 positive sizes"),
        (lambda: Shape(((0, 0), (1, 0), (1, 1)), 1e-9), "shape: expected a height above EPS"),
        (lambda: Shape(((0, 0), (1, 0)), 1.0), "shape: expected a footprint of 3 or more"),
        (lambda: Shape(((0, 0), (0, 1), (1, 1)), 1.0), "counter-clockwise footprint"),
        (lambda: Shape(((0, 0), (1, 0), (1, 1)), 1.0, (0.0, 1.0)), "box sizes"),
        (lambda: Pose(0, 0, math.inf), "pose: expected 4 finite numbers"),
        (lambda: Pose(0, "1", 0), "pose: expected 4 finite numbers"),
        (lambda: MortObject("", CUBE, Pose(0, 0, 0.5), Pose(0, 0, 0.5)), "object id"),
        (lambda: MortObject("a", (1, 1, 1), Pose(0, 0, 0.5), Pose(0, 0, 0.5)), "shape: expected a Shape"),
        (lambda: MortObject("a", CUBE, [0, 0, 0.5], Pose(0, 0, 0.5)), "start: expected a Pose"),
        (lambda: Instance("", (MortObject("a", CUBE, Pose(0, 0, 0.5), Pose(0, 0, 0.5)),)), "instance name"),
        (lambda: Instance("x", ()), "expected one or more MortObjects"),
        (
            lambda: Instance("x", (MortObject("a", CUBE, Pose(0, 0, 0.5), Pose(0, 0, 0.5)),) * 2),
            "duplicate object id 'a'",
        ),
    ],
)
def test_bad_model_values_are_refused(make, message):
    with pytest.raises(InstanceError, match=message.replace("(", r"\(")):
        make()


def test_bad_moves_and_plans_are_refused():
    with pytest.raises(PlanFormatError, match="expected start, goal or buffer, got 'table'"):
        Move("a", Loc.START, "table")
    with pytest.raises(PlanFormatError, match="object: expected a non-empty id"):
        Move("", Loc.START, Loc.GOAL)
    with pytest.raises(PlanFormatError, match="status: expected one of"):
        PlanResult("x", "p", "solved")
    assert Move("a", "start", "goal").dst is Loc.GOAL
    assert PlanResult("x", "p", "optimal", [Move("a", "start", "goal")]).moves[0].src is Loc.START
    assert PlanResult("x", "p", Status.OPTIMAL).status is Status.OPTIMAL


def test_model_errors_are_input_errors():
    # so the CLI maps them to exit 2, one line
    assert issubclass(InstanceError, InputError) and issubclass(PlanFormatError, InputError)


def test_good_values_still_build():
    inst = Instance("x", [MortObject("a", CUBE, Pose(0, 0, 0.5), Pose(2, 0, 0.5, math.pi / 2))])
    assert isinstance(inst.objects, tuple) and inst.obj("a").goal.yaw == math.pi / 2
