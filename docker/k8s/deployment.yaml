# graspd replicas. The image: docker build -f docker/Dockerfile -t graspd:0.1.0 . (push it to
# your registry and set `image` below). kubectl apply -f docker/k8s/
apiVersion: apps/v1
kind: Deployment
metadata:
  name: graspd
  labels: {app.kubernetes.io/name: graspd}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: graspd}
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxUnavailable: 0, maxSurge: 1}
  template:
    metadata:
      labels: {app.kubernetes.io/name: graspd}
    spec:
      # SIGTERM drains: /readyz 503, admitted sweeps finish (<= --max-deadline-ms + 1 s), exit 0.
      terminationGracePeriodSeconds: 65
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
      containers:
        - name: graspd
          image: graspd:0.1.0
          imagePullPolicy: IfNotPresent
          ports:
            - {name: http, containerPort: 8080}
          env:
            - {name: GRASPD_HOST, value: "0.0.0.0"}
            - {name: GRASPD_PORT, value: "8080"}
            # One sweep worker per CPU of the limit below.
            - {name: GRASPD_WORKERS, value: "2"}
            - {name: GRASPD_CACHE_BYTES, value: "64M"}
            # About 0.5 MiB resident per cached result (docs/operations.md, capacity): 512 fit
            # the 512Mi limit with room for the sweeps.
            - {name: GRASPD_CACHE_ENTRIES, value: "512"}
            - {name: GRASPD_LOG_FORMAT, value: json}
            # The shared second cache level (redis.yaml); optional: graspd serves without it.
            - {name: GRASPD_REDIS, value: "redis://graspd-redis:6379/0"}
            # - name: GRASPD_API_TOKEN
            #   valueFrom: {secretKeyRef: {name: graspd, key: api-token}}
          resources:
            requests: {cpu: "2", memory: 256Mi}
            limits: {cpu: "2", memory: 512Mi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          startupProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 1
            failureThreshold: 60
          livenessProbe:
            httpGet: {path: /livez, port: http}
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          readinessProbe:
            # 503 while starting, draining or overloaded: the Service stops sending new requests.
            httpGet: {path: /readyz, port: http}
            periodSeconds: 2
            timeoutSeconds: 2
            failureThreshold: 1
            successThreshold: 1
