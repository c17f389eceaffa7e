# Headless: DNS answers every ready pod's address, so clients (dns:///nudge.NAMESPACE.svc.cluster.local:50051,
# round_robin) spread calls over pods instead of pinning one connection to one pod behind a virtual IP.
apiVersion: v1
kind: Service
metadata:
  name: nudge
  labels: {app.kubernetes.io/name: nudge}
spec:
  clusterIP: None
  selector: {app.kubernetes.io/name: nudge}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc, protocol: TCP, appProtocol: grpc}
    - {name: metrics, port: 9090, targetPort: metrics, protocol: TCP}
