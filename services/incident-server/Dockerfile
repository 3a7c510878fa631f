# incident-server: FastAPI + SQLAlchemy (SQLite or PostgreSQL) + Zenoh ingest. No torch, no models.
# Build from the repository root (the service needs shared/ too):
#   docker build -f services/incident-server/Dockerfile -t artemis-hub .
# Required at run time: ARTEMIS_TOKENS (role:name:token,…; there is no default) and DATABASE_URL
# (e.g. postgresql+psycopg://artemis:<password>@postgres/artemis). Zenoh: ARTEMIS_ZENOH__MODE=client
# and ARTEMIS_ZENOH__CONNECT='["tcp/zenoh:7447"]' to join a site router.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /src
COPY pyproject.toml README.md ./
COPY shared/ shared/
COPY services/incident-server/artemis_hub/ services/incident-server/artemis_hub/
# setuptools' package search names every service folder; the others stay empty here.
RUN mkdir -p services/triage-api services/robot-agent services/web-ui sim \
    && pip install ".[hub]" \
    && rm -rf /src/build /src/*.egg-info

RUN useradd --system --uid 10002 --create-home --home-dir /var/lib/artemis hub
USER hub
WORKDIR /var/lib/artemis

ENV ARTEMIS_HOST=0.0.0.0 \
    ARTEMIS_PORT=8000 \
    DATABASE_URL=sqlite:////var/lib/artemis/hub.db
EXPOSE 8000 7447
HEALTHCHECK --interval=10s --timeout=3s --start-period=20s \
    CMD ["python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/readyz', timeout=2)"]
CMD ["artemis-hub"]
