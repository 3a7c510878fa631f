"""Schema migrations with Alembic, run at start-up so every hub is at the newest schema.

New migration after a model change: ``.venv/bin/alembic -c services/incident-server/alembic.ini
revision --autogenerate -m "what changed"`` (with DATABASE_URL pointing at a database at head).
"""

from pathlib import Path

from alembic import command
from alembic.config import Config
from sqlalchemy import Engine

MIGRATIONS = Path(__file__).resolve().parent / "migrations"


def alembic_config(url: str) -> Config:
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS))
    config.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    return config


def upgrade(engine: Engine) -> None:
    config = alembic_config(engine.url.render_as_string(hide_password=False))
    with engine.begin() as connection:
        config.attributes["connection"] = connection
        command.upgrade(config, "head")
