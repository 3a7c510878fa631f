"""The simulated battery: full at the start, empty after its endurance, never below zero."""

import pytest

from artemis_sim.battery import DEFAULT_ENDURANCE_S, charge_pct


def test_the_charge_falls_linearly_to_empty_and_stays_there() -> None:
    assert charge_pct(0.0) == 100.0
    assert charge_pct(DEFAULT_ENDURANCE_S / 2) == pytest.approx(50.0)
    assert charge_pct(60.0, endurance_s=75.0) == pytest.approx(20.0)  # where the robot turns back
    assert charge_pct(2 * DEFAULT_ENDURANCE_S) == 0.0
    with pytest.raises(ValueError, match="endurance"):
        charge_pct(1.0, endurance_s=0.0)
