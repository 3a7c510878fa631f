"""merge undo reason (why a merge was undone: the responder's reason, or the hub's), and merge
reasons as long as the API accepts (1000 characters; the column held 200)

Revision ID: 0006
Revises: 0005
Create Date: 2026-12-21 14:59:47.399356
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0006"
down_revision: str | None = "0005"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("victim_merge", schema=None) as batch_op:
        batch_op.add_column(sa.Column("undo_reason", sa.String(length=1000), nullable=True))
        batch_op.alter_column(
            "reason",
            existing_type=sa.VARCHAR(length=200),
            type_=sa.String(length=1000),
            existing_nullable=False,
        )


def downgrade() -> None:
    # Narrowing fails on PostgreSQL while a reason longer than 200 characters is stored: shorten it first.
    with op.batch_alter_table("victim_merge", schema=None) as batch_op:
        batch_op.alter_column(
            "reason",
            existing_type=sa.String(length=1000),
            type_=sa.VARCHAR(length=200),
            existing_nullable=False,
        )
        batch_op.drop_column("undo_reason")
