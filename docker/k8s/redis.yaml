# The shared second cache level of the graspd replicas (GRASPD_REDIS=redis://graspd-redis:6379/0
# in deployment.yaml). A cache, not a store: one replica, no persistence, LRU past 256 MB. When it
# is down graspd keeps answering from its own cache and by computing (docs/operations.md).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: graspd-redis
  labels: {app.kubernetes.io/name: graspd-redis}
spec:
  replicas: 1
  selector:
    matchLabels: {app.kubernetes.io/name: graspd-redis}
  template:
    metadata:
      labels: {app.kubernetes.io/name: graspd-redis}
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 999
        runAsGroup: 999
      containers:
        - name: redis
          image: redis:7.0
          args: ["--save", "", "--appendonly", "no", "--maxmemory", "256mb",
                 "--maxmemory-policy", "allkeys-lru"]
          ports:
            - {name: redis, containerPort: 6379}
          resources:
            requests: {cpu: 250m, memory: 300Mi}
            limits: {cpu: "1", memory: 320Mi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: data, mountPath: /data}
          readinessProbe:
            exec: {command: [redis-cli, ping]}
            periodSeconds: 5
          livenessProbe:
            tcpSocket: {port: redis}
            periodSeconds: 10
      volumes:
        - name: data
          emptyDir: {}
---
apiVersion: v1
kind: Service
metadata:
  name: graspd-redis
  labels: {app.kubernetes.io/name: graspd-redis}
spec:
  type: ClusterIP
  selector: {app.kubernetes.io/name: graspd-redis}
  ports:
    - {name: redis, port: 6379, targetPort: redis}
