# In-cluster address of the replicas: http://graspd:8080 (ready pods only).
apiVersion: v1
kind: Service
metadata:
  name: graspd
  labels: {app.kubernetes.io/name: graspd}
spec:
  type: ClusterIP
  selector: {app.kubernetes.io/name: graspd}
  ports:
    - {name: http, port: 8080, targetPort: http}
