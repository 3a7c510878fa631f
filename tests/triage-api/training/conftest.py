"""Small slices of the real data (read in place from ARTEMIS_DATA_DIR), shared by the training tests."""

import pandas as pd
import pytest

from artemis_triage.training import ktas, nhamcs


@pytest.fixture(scope="session")
def nhamcs_2020() -> pd.DataFrame:
    """The test year, cleaned (cached as parquet after the first read)."""
    return nhamcs.load_year(2020)


@pytest.fixture(scope="session")
def nhamcs_2019() -> pd.DataFrame:
    return nhamcs.load_year(2019)


@pytest.fixture(scope="session")
def ktas_frame() -> pd.DataFrame:
    return ktas.load()
