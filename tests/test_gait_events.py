"""gaitEvents.yaml read/write and the reference's searchsorted framelist convention."""

import numpy as np
import pytest

from analysis.gait_events import (
    GaitEvents,
    contact_mask,
    contacts_to_events,
    events_to_contacts,
    write_gait_events,
)
from analysis.sources.errors import SourceError
from analysis.sources.gait_events_file import read_gait_events


def test_contact_from_heel_strike_up_to_excluding_toe_off():
    t = np.arange(10) * 0.1
    mask = contact_mask(t, (0.0, 0.55), (0.3,))
    # frames: HS 0 -> 0, TO 0.3 -> searchsorted 3, HS 0.55 -> 6
    assert mask.tolist() == [True, True, True, False, False, False, True, True, True, True]


def test_toe_off_first_means_down_from_start():
    t = np.arange(6) * 1.0
    assert contact_mask(t, (4.0,), (2.0,)).tolist() == [True, True, False, False, True, True]


def test_round_trip_masks_events(tmp_path):
    t = np.linspace(0, 2, 201)
    left = (t < 0.5) | (t >= 1.2)
    right = (t >= 0.3) & (t < 1.5)
    events = contacts_to_events(t, left, right)
    assert events.l_heel_strike == (0.0, pytest.approx(1.2))
    write_gait_events(events, tmp_path / "gaitEvents.yaml")
    back = read_gait_events(tmp_path / "gaitEvents.yaml")
    assert back == events
    l2, r2 = events_to_contacts(back, t)
    assert np.array_equal(l2, left) and np.array_equal(r2, right)


def test_missing_key_is_named(tmp_path):
    path = tmp_path / "gaitEvents.yaml"
    path.write_text("l_heel_strike: [0.0]\nl_toe_off: [1.0]\nr_heel_strike: [0.5]\n")
    with pytest.raises(SourceError, match="r_toe_off"):
        read_gait_events(path)


def test_bad_value_is_named(tmp_path):
    path = tmp_path / "gaitEvents.yaml"
    path.write_text("l_heel_strike: [a]\nl_toe_off: []\nr_heel_strike: []\nr_toe_off: []\n")
    with pytest.raises(SourceError, match="l_heel_strike"):
        read_gait_events(path)


def test_as_dict_keys():
    assert list(GaitEvents((0.0,), (), (), ()).as_dict()) == ["l_heel_strike", "l_toe_off", "r_heel_strike", "r_toe_off"]
