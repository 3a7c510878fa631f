# ARTEMIS at an incident site. `docker compose up` runs the hub side; `--profile sim` adds the
# simulated world and three simulated robots. Secrets come from .env (copy .env.example and fill
# it in): nothing here has a default password or token, and compose refuses to start without them.
# (The project name is the folder name; the schema this file is checked against predates `name:`.)

x-hub-env: &hub-env
  DATABASE_URL: postgresql+psycopg://artemis:${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD in .env}@postgres:5432/artemis
  ARTEMIS_TOKENS: ${ARTEMIS_TOKENS:?set ARTEMIS_TOKENS in .env (role:name:token,...)}
  ARTEMIS_INCIDENT_ID: ${ARTEMIS_INCIDENT_ID:?set ARTEMIS_INCIDENT_ID in .env}
  ARTEMIS_INCIDENT_NAME: ${ARTEMIS_INCIDENT_NAME:-Incident}
  ARTEMIS_TRIAGE_URL: http://triage-api:8001
  ARTEMIS_ZENOH__MODE: client
  ARTEMIS_ZENOH__LISTEN: "[]"
  ARTEMIS_ZENOH__CONNECT: '["tcp/zenoh:7447"]'

x-robot: &robot
  build:
    context: .
    dockerfile: sim/Dockerfile
  profiles: ["sim"]
  restart: unless-stopped
  # On SIGTERM a robot ends an interview at the next question, reports and waits up to 3 s for the
  # hub's ack (ARTEMIS_ROBOT_STOP_FLUSH_S): more than Docker's default 10 s before SIGKILL.
  stop_grace_period: 30s
  depends_on:
    zenoh:
      condition: service_started
    sim-world:
      condition: service_started
  volumes:
    - robot-state:/var/lib/artemis/robots

services:
  zenoh:
    # The site's Zenoh router: robots, hubs and the world meet here (the official image; the
    # registry serves no zenohd for pip or apt).
    image: eclipse/zenoh:1.10.2
    restart: unless-stopped
    ports:
      - "7447:7447"
    environment:
      RUST_LOG: info

  postgres:
    image: postgres:15
    restart: unless-stopped
    environment:
      POSTGRES_USER: artemis
      POSTGRES_DB: artemis
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD in .env}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U artemis -d artemis"]
      interval: 5s
      timeout: 3s
      retries: 20

  triage-api:
    build:
      context: .
      dockerfile: services/triage-api/Dockerfile
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8001/readyz', timeout=2)"]
      interval: 10s
      timeout: 3s
      retries: 5

  hub:
    build:
      context: .
      dockerfile: services/incident-server/Dockerfile
    restart: unless-stopped
    environment: *hub-env
    depends_on:
      postgres:
        condition: service_healthy
      zenoh:
        condition: service_started
      triage-api:
        condition: service_healthy
    ports:
      - "8000:8000"
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/readyz', timeout=2)"]
      interval: 10s
      timeout: 3s
      retries: 5

  web-ui:
    # nginx serves the tablet app and relays /api (HTTP and the websocket) to the hub.
    image: nginx:1.27-alpine
    restart: unless-stopped
    depends_on:
      hub:
        condition: service_healthy
    ports:
      - "8080:8080"
    volumes:
      - ./services/web-ui/artemis_web/static:/usr/share/nginx/html:ro
      - ./services/web-ui/nginx.conf:/etc/nginx/conf.d/default.conf:ro
    healthcheck:
      test: ["CMD", "wget", "-q", "-O", "-", "http://127.0.0.1:8080/healthz"]
      interval: 10s
      timeout: 3s
      retries: 5

  sim-world:
    build:
      context: .
      dockerfile: sim/Dockerfile
    profiles: ["sim"]
    restart: unless-stopped
    environment:
      MUJOCO_GL: egl
    command: >-
      artemis-sim world --scene /app/sim/scenes/site-demo.json --listen tcp/0.0.0.0:7450
      --robot robot-1:2.0,2.0,0.785 --robot robot-2:38.0,2.0,2.356 --robot robot-3:20.0,38.0,-1.571

  robot-1:
    <<: *robot
    environment:
      ARTEMIS_ROBOT_ROBOT_ID: robot-1
      ARTEMIS_ROBOT_INCIDENT_ID: ${ARTEMIS_INCIDENT_ID:?set ARTEMIS_INCIDENT_ID in .env}
      ARTEMIS_ROBOT_ZENOH__MODE: client
      ARTEMIS_ROBOT_ZENOH__LISTEN: "[]"  # the router routes between clients
      ARTEMIS_ROBOT_ZENOH__CONNECT: '["tcp/zenoh:7447", "tcp/sim-world:7450"]'
    command: ["artemis-robot", "--mission", "search", "--scene", "/app/sim/scenes/site-demo.json"]

  robot-2:
    <<: *robot
    environment:
      ARTEMIS_ROBOT_ROBOT_ID: robot-2
      ARTEMIS_ROBOT_INCIDENT_ID: ${ARTEMIS_INCIDENT_ID:?set ARTEMIS_INCIDENT_ID in .env}
      ARTEMIS_ROBOT_ZENOH__MODE: client
      ARTEMIS_ROBOT_ZENOH__LISTEN: "[]"  # the router routes between clients
      ARTEMIS_ROBOT_ZENOH__CONNECT: '["tcp/zenoh:7447", "tcp/sim-world:7450"]'
    command: ["artemis-robot", "--mission", "search", "--scene", "/app/sim/scenes/site-demo.json"]

  robot-3:
    <<: *robot
    environment:
      ARTEMIS_ROBOT_ROBOT_ID: robot-3
      ARTEMIS_ROBOT_INCIDENT_ID: ${ARTEMIS_INCIDENT_ID:?set ARTEMIS_INCIDENT_ID in .env}
      ARTEMIS_ROBOT_ZENOH__MODE: client
      ARTEMIS_ROBOT_ZENOH__LISTEN: "[]"  # the router routes between clients
      ARTEMIS_ROBOT_ZENOH__CONNECT: '["tcp/zenoh:7447", "tcp/sim-world:7450"]'
    command: ["artemis-robot", "--mission", "search", "--scene", "/app/sim/scenes/site-demo.json"]

volumes:
  pgdata:
  robot-state:
