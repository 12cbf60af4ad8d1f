# One address for all replicas. Clients reach it as http://rollout:8080 inside the namespace: the
# Deployment lists that name in ROLLOUT_ALLOWED_HOSTS, since the server answers only the Host
# names it knows (421 otherwise).
apiVersion: v1
kind: Service
metadata:
  name: rollout
  labels:
    app.kubernetes.io/name: rollout
spec:
  selector:
    app.kubernetes.io/name: rollout
    app.kubernetes.io/component: server
  ports:
    - name: http
      port: 8080
      targetPort: http
  # A live run's WebSocket and its commands (pause, disturb, cancel) reach the process that runs
  # it; keeping one client on one replica sends the stream it opens after submitting there too.
  sessionAffinity: ClientIP
