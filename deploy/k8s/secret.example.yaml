# The Secret the Deployment reads: the database URI (mounted as a file, given with --db-file) and
# the bearer token (ROLLOUT_TOKEN). Placeholders only: copy it out of the repository, put in the
# real values, apply the copy, and do not commit it (or use kubectl create secret: README.md,
# "Running on many machines"). connect_timeout bounds how long a replica waits for an unreachable
# database when it opens a connection (libpq, seconds).
apiVersion: v1
kind: Secret
metadata:
  name: rollout
  labels:
    app.kubernetes.io/name: rollout
type: Opaque
stringData:
  db-uri: postgresql://rollout:CHANGE-ME@postgres.example:5432/rollout?connect_timeout=5
  token: CHANGE-ME
