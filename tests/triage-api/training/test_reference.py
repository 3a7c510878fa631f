"""The reference baselines' complaint column: one categorical code per training value."""

import pandas as pd

from artemis_triage.training import reference


def test_complaint_codes_follow_training_frequency_and_unseen_values_share_the_last_code() -> None:
    train = pd.DataFrame(
        {"complaint_category": ["chest_pain", "chest_pain", "fever"], "rfv1_group": [1, 2, 2]}
    )
    test = pd.DataFrame({"complaint_category": ["fever", "burns"], "rfv1_group": [2, 9]})

    categories, categories_test = reference._group_codes(train, test, column="complaint_category")
    groups, groups_test = reference._group_codes(train, test)

    assert categories[:, 0].tolist() == [0.0, 0.0, 1.0]
    assert categories_test[:, 0].tolist() == [1.0, 254.0]
    assert groups[:, 0].tolist() == [1.0, 0.0, 0.0]
    assert groups_test[:, 0].tolist() == [0.0, 254.0]
