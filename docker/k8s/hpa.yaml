# Scale on CPU: sweeps are CPU-bound (one worker per CPU). Needs metrics-server.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: graspd
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: graspd}
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
