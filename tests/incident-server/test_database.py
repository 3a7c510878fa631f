"""Column types: UTC datetimes and pre-encoded JSON behave on SQLite as SQLAlchemy's own types do."""

from datetime import UTC, datetime, timedelta, timezone

import pytest
from sqlalchemy import JSON, Column, Integer, MetaData, Table, create_engine, insert, select, text
from sqlalchemy.dialects import sqlite
from sqlalchemy.exc import StatementError

from artemis_hub.database.core import EncodedJson, UtcDateTime, dump_json

TIMES = [
    datetime(2026, 1, 1, 12, 0, tzinfo=timezone(timedelta(hours=2))),
    datetime(2026, 1, 1, 10, 0, 0, 1, tzinfo=UTC),
    datetime(5, 1, 1, tzinfo=UTC),
]


def _table() -> tuple[Table, MetaData]:
    metadata = MetaData()
    table = Table("t", metadata, Column("id", Integer, primary_key=True), Column("at", UtcDateTime()))
    return table, metadata


def test_sqlite_text_is_what_sqlalchemy_writes_so_text_order_is_time_order() -> None:
    engine = create_engine("sqlite://")
    table, metadata = _table()
    metadata.create_all(engine)
    reference = sqlite.DATETIME().bind_processor(sqlite.dialect())
    assert reference is not None
    with engine.begin() as connection:
        connection.execute(insert(table), [{"at": t} for t in TIMES])
        stored = [row[0] for row in connection.execute(text("SELECT at FROM t ORDER BY id"))]
        assert stored == [reference(t.astimezone(UTC)) for t in TIMES]
        assert [row[0] for row in connection.execute(select(table.c.at).order_by(table.c.id))] == TIMES
        with pytest.raises(StatementError, match="naive datetime"):
            connection.execute(insert(table), {"at": datetime(2026, 1, 1)})


def test_encoded_json_is_stored_as_given_and_reads_back_as_json() -> None:
    engine = create_engine("sqlite://", json_serializer=dump_json)
    metadata = MetaData()
    table = Table("j", metadata, Column("id", Integer, primary_key=True), Column("doc", JSON))
    metadata.create_all(engine)
    with engine.begin() as connection:
        connection.execute(insert(table), [{"doc": EncodedJson('{"a":[1,2]}')}, {"doc": "plain text"}])
        assert [r[0] for r in connection.execute(select(table.c.doc).order_by(table.c.id))] == [
            {"a": [1, 2]},
            "plain text",
        ]
