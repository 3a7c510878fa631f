"""Every acuity ever given to a victim, with where it came from. Rows are never updated."""

from datetime import datetime
from typing import Any

from sqlalchemy import JSON, ForeignKey, Integer, String
from sqlalchemy.orm import Mapped, mapped_column

from artemis_hub.database.core import Base, UtcDateTime


class Assessment(Base):
    __tablename__ = "assessment"

    id: Mapped[int] = mapped_column(primary_key=True)
    victim_id: Mapped[int] = mapped_column(ForeignKey("victim.id"), index=True)
    created_at: Mapped[datetime] = mapped_column(UtcDateTime())
    # "model", "responder-confirm", "responder-override"; "merge-carried" (a responder's acuity from a
    # victim merged in) and "merge-undone" (that merge undone: back to this victim's own acuity)
    source: Mapped[str] = mapped_column(String(32))
    acuity: Mapped[int] = mapped_column(Integer)
    mci_category: Mapped[str] = mapped_column(String(16))
    probabilities: Mapped[dict[str, float] | None] = mapped_column(JSON)
    rules_fired: Mapped[list[str]] = mapped_column(JSON, default=list)
    model_name: Mapped[str | None] = mapped_column(String(100))
    model_version: Mapped[str | None] = mapped_column(String(100))
    model_sha256: Mapped[str | None] = mapped_column(String(64))
    request: Mapped[dict[str, Any] | None] = mapped_column(JSON)  # what the model was asked
    actor: Mapped[str | None] = mapped_column(String(100))  # the responder, for "responder" rows
    reason: Mapped[str | None] = mapped_column(String(1000))
    merge_id: Mapped[int | None] = mapped_column(ForeignKey("victim_merge.id"))  # for merge-* rows
