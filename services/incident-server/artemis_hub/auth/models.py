"""Who may do what: bearer tokens, each with a name (for the audit log) and one role."""

from enum import StrEnum

from pydantic import BaseModel


class Role(StrEnum):
    ROBOT = "robot"  # ingest only
    RESPONDER = "responder"  # read everything, act on victims
    EMS_READ = "ems-read"  # read only (EMS systems, a regional centre)
    ADMIN = "admin"  # everything, including the site map


class Principal(BaseModel):
    name: str
    role: Role


READERS = frozenset({Role.RESPONDER, Role.EMS_READ, Role.ADMIN})
ACTORS = frozenset({Role.RESPONDER, Role.ADMIN})
INGESTERS = frozenset({Role.ROBOT, Role.ADMIN})
ADMINS = frozenset({Role.ADMIN})
