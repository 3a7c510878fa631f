"""UTC timestamps: every time in a contract is timezone-aware and normalised to UTC."""

from datetime import UTC, datetime
from typing import Annotated

from pydantic import AfterValidator, AwareDatetime


def _to_utc(value: datetime) -> datetime:
    # Near datetime.min/max the shift to UTC leaves the representable range and Python raises
    # OverflowError, which pydantic would pass through unnamed (a 500, a dead ingest thread).
    try:
        return value.astimezone(UTC)
    except OverflowError as exc:
        raise ValueError("the time is out of range once converted to UTC") from exc


UtcDatetime = Annotated[AwareDatetime, AfterValidator(_to_utc)]


def utc_now() -> datetime:
    return datetime.now(UTC)
