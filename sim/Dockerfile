# The simulated site and robot agents (compose profile "sim"): MuJoCo world, BlazePose, speech.
# Build from the repository root: docker build -f sim/Dockerfile -t artemis-sim .
# No torch: the agents read the triage model through onnxruntime only if they triage locally.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    MUJOCO_GL=egl
# GL for MuJoCo's offscreen rendering and OpenCV/mediapipe; espeak-ng for the robot's and victims' voices.
RUN apt-get update \
    && apt-get install -y --no-install-recommends libgl1 libegl1 libgles2 espeak-ng \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /app
COPY pyproject.toml README.md ./
COPY shared/ shared/
COPY services/ services/
COPY sim/ sim/
RUN pip install ".[robot,sim]" && rm -rf /app/build /app/*.egg-info
RUN useradd --system --uid 10003 --create-home --home-dir /var/lib/artemis artemis
USER artemis
WORKDIR /var/lib/artemis
CMD ["artemis-sim", "--help"]
