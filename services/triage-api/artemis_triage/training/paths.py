"""Where the read-only data lives and where derived files may be written.

The data sets are read in place (``../shared/data`` beside the repository, read-only in CI);
everything derived from them (unpacked SAS files, parquet caches, augmented exports) goes to the
cache folder, which is git-ignored, so no patient record ever enters the repository.
"""

import hashlib
import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[4]


def data_dir() -> Path:
    return Path(os.environ.get("ARTEMIS_DATA_DIR", REPO_ROOT.parent / "shared" / "data"))


def cache_dir() -> Path:
    path = Path(os.environ.get("ARTEMIS_CACHE_DIR", REPO_ROOT / ".cache"))
    path.mkdir(parents=True, exist_ok=True)
    return path


def models_dir() -> Path:
    return REPO_ROOT / "services" / "triage-api" / "models"


def reports_dir() -> Path:
    return REPO_ROOT / "reports" / "triage"


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
