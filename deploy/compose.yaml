# PostgreSQL 15 and two replicas of rollout-server on one machine, each replica also serving the
# viewer: http://127.0.0.1:8081/ and http://127.0.0.1:8082/. Before the first start create
# deploy/secrets/ and deploy/.env (README.md, "Running on many machines", which also says what
# several replicas on one database can and cannot do today). From the deploy/ folder:
#   docker compose up -d --build
# tests/deploy/compose.test.mjs checks this file against rollout-server --help and the Dockerfile,
# and starts the server with each replica's options.
name: rollout

# What the replicas share; each one adds its name and its port below. A replica keeps nothing of
# its own: everything it stores is in the database, so any number of them are the same program.
x-replica: &replica
  image: rollout
  build:
    context: ..
    dockerfile: Dockerfile
  restart: unless-stopped
  depends_on:
    db:
      condition: service_healthy
  secrets: [db_uri]
  environment:
    # The URI holds the password: read from the secret's file, never given on a command line,
    # where every user of the machine sees it (ps). --db-file wins over the image's ROLLOUT_DB.
    ROLLOUT_DB_FILE: /run/secrets/db_uri
    # Required for POST/DELETE and live commands; compose refuses to start without it.
    ROLLOUT_TOKEN: ${ROLLOUT_TOKEN:?set ROLLOUT_TOKEN in deploy/.env (README, Running on many machines)}
  # The image's volume /data holds a SQLite file that a replica on PostgreSQL never opens; a tmpfs
  # instead of an anonymous volume per replica, so that nothing outlives the container.
  tmpfs: [/data]
  # 200 from GET /api/health, so `docker compose ps` shows a replica whose database does not answer
  # (503) as unhealthy; the image's own check only connects. The image has bash but no curl.
  healthcheck:
    test:
      - CMD
      - bash
      - -c
      - >-
        exec 3<>/dev/tcp/127.0.0.1/8080 &&
        printf 'GET /api/health HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n' >&3 &&
        head -n 1 <&3 | grep -q ' 200 '
    interval: 10s
    timeout: 3s
    retries: 3
    start_period: 20s

services:
  db:
    image: postgres:15
    restart: unless-stopped
    environment:
      POSTGRES_USER: rollout
      POSTGRES_DB: rollout
      POSTGRES_PASSWORD_FILE: /run/secrets/postgres_password
    secrets: [postgres_password]
    volumes:
      - pgdata:/var/lib/postgresql/data
    # Over TCP, not the Unix socket: on its first start the image initialises the database with a
    # temporary server that listens on the socket only, and a replica connecting then would fail.
    healthcheck:
      test: ["CMD", "pg_isready", "--host=127.0.0.1", "--username=rollout", "--dbname=rollout"]
      interval: 5s
      timeout: 3s
      retries: 20
      start_period: 30s

  # Loopback only: the token guards changes, but anyone who reaches a port can read every run.
  rollout-1:
    <<: *replica
    command: ["--replica-id", "rollout-1"]
    ports: ["127.0.0.1:8081:8080"]

  rollout-2:
    <<: *replica
    command: ["--replica-id", "rollout-2"]
    ports: ["127.0.0.1:8082:8080"]

volumes:
  pgdata:

# Files made by hand, kept out of git (deploy/.gitignore). Compose mounts each as it is, so they
# must be readable by the containers' users (postgres, and rollout with uid 999).
secrets:
  postgres_password:
    file: ./secrets/postgres_password
  db_uri:
    file: ./secrets/db_uri
