# The responders' web app: the static tablet app plus the same-origin relay of /api/* (HTTP and
# the websocket stream) to the incident server. Build from the repository root:
#   docker build -f services/web-ui/Dockerfile -t artemis-web .
# Run: docker run -p 8080:8080 -e ARTEMIS_WEB_HUB_URL=http://hub:8000 artemis-web
# (nginx.conf beside this file is an alternative front for compose: it serves the same files.)
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1 PIP_NO_CACHE_DIR=1
WORKDIR /app
# Only what artemis_web imports: the shared contracts are not needed by the relay.
COPY pyproject.toml README.md ./
COPY shared ./shared
COPY services ./services
COPY sim ./sim
RUN pip install ".[web]" && useradd --system --uid 10001 artemis
USER artemis
ENV ARTEMIS_WEB_HOST=0.0.0.0 ARTEMIS_WEB_PORT=8080
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s CMD python -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8080/healthz', timeout=2)"
CMD ["artemis-web"]
