"""Typed FastAPI dependencies (the full-stack-fastapi-template style)."""

from collections.abc import Callable, Iterator
from typing import Annotated

from fastapi import Depends, HTTPException, Path, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.auth.models import ACTORS, ADMINS, INGESTERS, READERS, Principal, Role
from artemis_hub.auth.service import identify
from artemis_hub.config import HubSettings
from artemis_hub.robot.orders import OrderSender

_bearer = HTTPBearer(auto_error=False, description="a token configured in ARTEMIS_TOKENS")


def get_session(request: Request) -> Iterator[Session]:
    with request.app.state.session_factory() as session:
        yield session


def get_factory(request: Request) -> sessionmaker[Session]:
    factory: sessionmaker[Session] = request.app.state.session_factory
    return factory


def get_orders(request: Request) -> OrderSender:
    orders: OrderSender = request.app.state.ingest.orders
    return orders


def get_settings(request: Request) -> HubSettings:
    settings: HubSettings = request.app.state.settings
    return settings


def _require(roles: frozenset[Role]) -> Callable[..., Principal]:
    def check(
        request: Request, credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)]
    ) -> Principal:
        principal = identify(request.app.state.principals, credentials.credentials if credentials else None)
        if principal is None:
            raise HTTPException(
                401, "a valid bearer token is required", headers={"WWW-Authenticate": "Bearer"}
            )
        request.state.principal = principal  # for the audit log
        if principal.role not in roles:
            raise HTTPException(403, f"role {principal.role.value!r} may not do this")
        return principal

    return check


SessionDep = Annotated[Session, Depends(get_session)]
SettingsDep = Annotated[HubSettings, Depends(get_settings)]
FactoryDep = Annotated[sessionmaker[Session], Depends(get_factory)]
OrdersDep = Annotated[OrderSender, Depends(get_orders)]
Reader = Annotated[Principal, Depends(_require(READERS))]
Actor = Annotated[Principal, Depends(_require(ACTORS))]
Ingester = Annotated[Principal, Depends(_require(INGESTERS))]
Admin = Annotated[Principal, Depends(_require(ADMINS))]

# Row ids are 32-bit everywhere (SQLite and PostgreSQL INTEGER): larger numbers cannot name a row.
MAX_ID = 2**31 - 1
RowId = Annotated[int, Path(ge=1, le=MAX_ID)]
