# Replicas of rollout-server on one PostgreSQL database (given in the Secret `rollout`, see
# secret.example.yaml). Every replica is the same stateless program: what it stores is in the
# database, so a pod can be replaced or moved at any time. README.md, "Running on many machines",
# says what several replicas on one database can and cannot do today.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rollout
  labels:
    app.kubernetes.io/name: rollout
    app.kubernetes.io/component: server
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: rollout
      app.kubernetes.io/component: server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: rollout
        app.kubernetes.io/component: server
    spec:
      automountServiceAccountToken: false
      # The image's user `rollout` has the fixed uid and gid 999 (Dockerfile): the kubelet can only
      # check runAsNonRoot against a numeric user.
      securityContext:
        runAsNonRoot: true
        runAsUser: 999
        runAsGroup: 999
        fsGroup: 999
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: rollout
          image: rollout
          imagePullPolicy: IfNotPresent
          # The URI holds the password: read from the Secret's file, never put on the command line
          # or in the environment of the pod spec.
          args: ["--db-file", "/run/secrets/rollout/db-uri"]
          env:
            # Shown by GET /api/health ("replica") and in the logs: which pod answered.
            - name: ROLLOUT_REPLICA_ID
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
            - name: ROLLOUT_TOKEN
              valueFrom:
                secretKeyRef:
                  name: rollout
                  key: token
            # The Service's name (service.yaml); add the names clients use, e.g. an Ingress host.
            - name: ROLLOUT_ALLOWED_HOSTS
              value: rollout
          ports:
            - name: http
              containerPort: 8080
          # Readiness is the database: /api/health answers 503 while it cannot be reached, and the
          # Service then sends requests to the replicas that can.
          readinessProbe:
            httpGet:
              path: /api/health
              port: http
              # The kubelet sends the pod's IP as Host, which the server refuses (421): the probes
              # say they call the pod from the inside, as localhost.
              httpHeaders:
                - name: Host
                  value: localhost
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          # Liveness is the process, not the database: restarting every replica while PostgreSQL
          # is down would not bring it back, and a replica that starts without it exits. So not
          # /api/health (503 then, and it waits on the database's answer) but a route that never
          # touches the database, answered by the same network threads.
          livenessProbe:
            httpGet:
              path: /api/scenarios
              port: http
              httpHeaders:
                - name: Host
                  value: localhost
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 6
          # Start-up recovers the database's unfinished runs before the server listens.
          startupProbe:
            httpGet:
              path: /api/scenarios
              port: http
              httpHeaders:
                - name: Host
                  value: localhost
            periodSeconds: 2
            failureThreshold: 60
          # The image's defaults: 2 simulation threads for batch runs and 4 for live runs, 2
          # network threads; a server holds ~30 MB at rest (BENCHMARKS.md).
          resources:
            requests:
              cpu: 500m
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: secrets
              mountPath: /run/secrets/rollout
              readOnly: true
            # The image's volume; a replica on PostgreSQL writes nothing there.
            - name: data
              mountPath: /data
      volumes:
        - name: secrets
          secret:
            secretName: rollout
            items:
              - key: db-uri
                path: db-uri
            defaultMode: 0440
        - name: data
          emptyDir: {}
