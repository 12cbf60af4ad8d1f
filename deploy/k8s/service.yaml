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
  # Any replica serves any run (a viewer elsewhere gets it relayed through the database, and
  # commands are passed on), but a client kept on one replica watches the runs it submits
  # there straight from memory.
  sessionAffinity: ClientIP
