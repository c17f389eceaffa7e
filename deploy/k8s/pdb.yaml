apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: nudge
  labels: {app.kubernetes.io/name: nudge}
spec:
  minAvailable: 1
  selector:
    matchLabels: {app.kubernetes.io/name: nudge}
