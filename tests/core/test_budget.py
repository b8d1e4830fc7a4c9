"""The time budget of durable writes."""

from __future__ import annotations

import time

import pytest

from pdegran.core.budget import WriteBudget


def test_a_budget_waits_until_writing_took_at_most_its_share():
    """After a write of cost c, the next is due once c / share has passed."""
    budget = WriteBudget(0.5)
    assert budget.due()  # the first write: nothing measured yet
    with budget.spending():
        time.sleep(0.05)
    assert not budget.due()
    time.sleep(0.12)  # more than 0.05 / 0.5
    assert budget.due()


def test_no_share_writes_at_every_chance():
    budget = WriteBudget()
    with budget.spending():
        time.sleep(0.01)
    assert budget.due()


@pytest.mark.parametrize("share", [0, -0.1, 1.5, float("nan"), "a"])
def test_a_share_outside_0_1_is_refused(share):
    with pytest.raises(ValueError, match="share of time spent writing"):
        WriteBudget(share)
