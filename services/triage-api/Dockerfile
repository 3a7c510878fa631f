# triage-api: FastAPI + onnxruntime, no torch, no training code's dependencies.
# Build from the repository root (the service needs shared/ too):
#   docker build -f services/triage-api/Dockerfile -t artemis-triage .
#   docker run --rm -p 8001:8001 artemis-triage
# The model (services/triage-api/models/model.onnx + model.json) is baked in; mount another folder
# on /models and set ARTEMIS_TRIAGE_MODEL_DIR=/models to serve a different one. Without a model whose
# sha256 matches its metadata the container stays up and answers 503 (readiness fails).
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /src
COPY pyproject.toml README.md ./
COPY shared/ shared/
COPY services/triage-api/artemis_triage/ services/triage-api/artemis_triage/
# setuptools' package search names every service folder; the others stay empty here.
RUN mkdir -p services/incident-server services/robot-agent services/web-ui sim \
    && pip install ".[triage]" \
    && rm -rf /src/build /src/*.egg-info

COPY services/triage-api/models/ /models/
RUN useradd --system --uid 10001 --no-create-home triage
USER triage
WORKDIR /tmp

ENV ARTEMIS_TRIAGE_HOST=0.0.0.0 \
    ARTEMIS_TRIAGE_PORT=8001 \
    ARTEMIS_TRIAGE_MODEL_DIR=/models
EXPOSE 8001
HEALTHCHECK --interval=10s --timeout=3s --start-period=10s \
    CMD ["python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8001/readyz', timeout=2)"]
CMD ["artemis-triage", "--no-access-log"]
