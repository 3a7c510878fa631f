"""The migrations build exactly the schema the models describe, and a hub upgraded mid-incident
keeps what it had stored."""

from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy import text

from artemis_hub.database.core import make_engine
from artemis_hub.database.migrate import alembic_config, upgrade
from artemis_hub.database.models import Base


def test_the_migrated_schema_matches_the_models(database_url: str) -> None:
    engine = make_engine(database_url)
    upgrade(engine)
    with engine.connect() as connection:
        differences = compare_metadata(MigrationContext.configure(connection), Base.metadata)
    engine.dispose()
    assert differences == []  # a model changed without its migration (see database/migrate.py)


def test_an_older_database_upgrades_with_its_victims_and_robots_kept(database_url: str) -> None:
    engine = make_engine(database_url)
    config = alembic_config(engine.url.render_as_string(hide_password=False))
    upgrade(engine)
    with engine.begin() as connection:  # the shared Postgres database is at head: step back
        config.attributes["connection"] = connection
        command.downgrade(config, "0001")
    with engine.begin() as connection:
        connection.execute(
            text(
                "INSERT INTO victim (incident_id, state, found_at, updated_at, needs_triage, inputs_version)"
                " VALUES ('inc', 'deceased', :at, :at, false, 0)"
            ),
            {"at": "2026-12-21 04:00:00+00:00"},
        )
        connection.execute(
            text(
                "INSERT INTO robot (incident_id, robot_id, last_seen_at, status_seq)"
                " VALUES ('inc', 'r1', :at, 7)"
            ),
            {"at": "2026-12-21 04:00:00+00:00"},
        )
    upgrade(engine)
    with engine.connect() as connection:
        states = connection.execute(text("SELECT state FROM victim")).scalars().all()
        changes = connection.execute(text("SELECT count(*) FROM victim_state_change")).scalar_one()
        robots = connection.execute(text("SELECT robot_id, hold, order_revision FROM robot")).all()
    engine.dispose()
    assert (states, changes) == (["deceased"], 0)
    assert [(r, bool(h), n) for r, h, n in robots] == [("r1", False, 0)]  # known robots are not held
