"""Compatible bindings of abstract actions: typing, couplings, stage restrictions."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cbl.errors import CblRuntimeError
from cbl.lang.checked import ControllerAction, PrimitiveDef, Slot
from cbl.learn.bindings import ActionChoices
from cbl.robot import robot_by_name

DEXTER = robot_by_name("dexter")
REACH = PrimitiveDef("reach", Slot("x", "type", "x", ("x_sat",)),
                     Slot("arm", "class", "theta", DEXTER.classes["arm"]))
TOUCH = PrimitiveDef("touch", Slot("f", "type", "f", DEXTER.sensors_of("f")),
                     Slot("hand", "class", "theta", DEXTER.classes["hand"]))
TOUCH_LEFT = PrimitiveDef("touch", Slot("f", "type", "f", DEXTER.sensors_of("f")),
                          Slot("hand_left", "resource", "theta", ("hand_left",)))
TOUCH_REACH = ControllerAction((TOUCH, REACH))


def test_reach_binds_each_arm():
    c = ActionChoices.of(ControllerAction((REACH,)), DEXTER)
    assert c.bindings() == [{"reach.sensor": "x_sat", "reach.effector": a}
                            for a in ("arm_left", "arm_right", "arm_both")]
    assert c.labels == ("reach(x_sat, arm_left)", "reach(x_sat, arm_right)", "reach(x_sat, arm_both)")


def test_couplings_hold_within_a_primitive():
    c = ActionChoices.of([TOUCH], DEXTER)
    assert [(b["touch.sensor"], b["touch.effector"]) for b in c.bindings()] == [
        ("f_hand_left", "hand_left"), ("f_hand_right", "hand_right"), ("f_hand_both", "hand_both")]
    bound = ActionChoices.of([TOUCH_LEFT], DEXTER)
    assert bound.bindings() == [{"touch.sensor": "f_hand_left"}]  # the bound effector is no slot
    assert bound.labels == ("touch(f_hand_left, hand_left)",)


def test_composite_binds_every_open_slot():
    c = ActionChoices.of(TOUCH_REACH, DEXTER)
    assert len(c) == 3  # each hand with the arm it is mounted on
    assert [s.key for s in c.slots] == ["touch.sensor", "touch.effector", "reach.sensor",
                                        "reach.effector"]
    assert c.labels[0] == "touch(f_hand_left, hand_left) <| reach(x_sat, arm_left)"
    for b in c.bindings():
        assert b["touch.sensor"] == "f_" + b["touch.effector"]
        assert DEXTER.effectors[b["touch.effector"]].mount == b["reach.effector"]


def test_only_restricts_the_slots_it_names():
    c = ActionChoices.of(TOUCH_REACH, DEXTER)
    kept = [c.binding(i) for i in range(len(c)) if c.allowed(i, {"arm_left", "hand_left"})]
    assert kept == [{"touch.sensor": "f_hand_left", "touch.effector": "hand_left",
                     "reach.sensor": "x_sat", "reach.effector": "arm_left"}]
    arms = [c.binding(i)["reach.effector"] for i in range(len(c)) if c.allowed(i, {"arm_both"})]
    assert arms == ["arm_both"]  # the hand slot is free, but the mount pins it to hand_both
    assert all(c.allowed(i, None) for i in range(len(c)))


def test_index_checks_the_binding():
    c = ActionChoices.of(TOUCH_REACH, DEXTER)
    b = c.binding(1)
    assert c.index(b) == 1 and c.index(dict(reversed(b.items()))) == 1
    with pytest.raises(CblRuntimeError, match="not a compatible binding"):
        c.index({**b, "touch.sensor": "f_hand_both"})
    with pytest.raises(CblRuntimeError, match="maps exactly"):
        c.index({"reach.effector": "arm_left"})
    with pytest.raises(CblRuntimeError, match="controller action"):
        ActionChoices.of([], DEXTER)


RESOURCES = sorted(DEXTER.resources)


@settings(max_examples=80, deadline=None)
@given(only=st.sets(st.sampled_from(RESOURCES)))
def test_allowed_bindings_respect_couplings_and_only(only):
    c = ActionChoices.of(TOUCH_REACH, DEXTER)
    for i in range(len(c)):
        b = c.binding(i)
        ok = all(v in only for s, v in zip(c.slots, c.values[i]) if set(s.candidates) & only)
        assert c.allowed(i, only) == ok
        assert DEXTER.sensors[b["touch.sensor"]].coupled == b["touch.effector"]
