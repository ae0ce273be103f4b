"""Phase labels from contact masks: SS, DS split by the preceding single support, flight; stance foot."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.phases import Phase, phases_from_contacts, stance_foot


def test_phase_sequence_and_stance():
    left = np.array([1, 1, 1, 1, 0, 0, 1, 1, 1, 0, 0], bool)
    right = np.array([1, 0, 0, 1, 1, 1, 1, 0, 0, 0, 1], bool)
    phase = phases_from_contacts(left, right)
    p = Phase
    assert phase.tolist() == [p.DS, p.SS_L, p.SS_L, p.DS_FL, p.SS_R, p.SS_R, p.DS_FR, p.SS_L, p.SS_L, p.FLIGHT, p.SS_R]
    assert stance_foot(phase).tolist() == [-1, 0, 0, 0, 1, 1, 1, 0, 0, -1, 1]


def test_mismatched_masks():
    with pytest.raises(ValueError, match="equal length"):
        phases_from_contacts(np.ones(3, bool), np.ones(4, bool))
