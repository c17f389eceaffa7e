# The exported models (artifacts/<domain>/...), written once (e.g. kubectl cp from a training job), read by
# every pod. Or build the with-models image target and drop this volume.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: nudge-models
  labels: {app.kubernetes.io/name: nudge}
spec:
  accessModes: [ReadOnlyMany]
  resources:
    requests: {storage: 1Gi}
