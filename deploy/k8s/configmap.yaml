# Flags of python -m service as NUDGE_<FLAG> (docs/deploy.md lists them all). grace + preStop must stay
# below the Deployment's terminationGracePeriodSeconds (tests/deploy/test_k8s.py checks it).
apiVersion: v1
kind: ConfigMap
metadata:
  name: nudge-flags
  labels: {app.kubernetes.io/name: nudge}
data:
  NUDGE_HOST: "0.0.0.0"
  # plaintext inside the cluster network (the kubelet's gRPC probes speak plaintext); terminate TLS at the
  # mesh or ingress, or set NUDGE_TLS_CERT/NUDGE_TLS_KEY from a Secret and switch the probes to exec
  NUDGE_ALLOW_INSECURE_REMOTE: "1"
  NUDGE_PORT: "50051"
  NUDGE_ARTIFACTS: /models
  NUDGE_RECORDINGS: /recordings
  # one worker process per CPU of the container's limit
  NUDGE_WORKERS: "2"
  NUDGE_THREADS: "4"
  # with the kubelet's static CPU manager (this pod Guaranteed, whole CPUs) set "1": each worker stays on
  # one of the pod's CPUs (docs/deploy.md, Cores); on shared cores leave it off
  NUDGE_PIN_CPUS: "0"
  NUDGE_GRACE: "20"
  NUDGE_METRICS_PORT: "9090"
  NUDGE_MAX_CONNECTION_AGE_S: "300"
  NUDGE_MAX_BATCH: "64"
  NUDGE_MAX_MESSAGE_BYTES: "4194304"
  NUDGE_MAX_CONCURRENT_RPCS: "64"
  NUDGE_LOG_FORMAT: json
  # keep the recordings volume (sizeLimit 2Gi) from filling: the oldest files go first
  NUDGE_RECORDINGS_MAX_BYTES: "1610612736"
  NUDGE_RECORDINGS_MAX_FILES: "10000"
  NUDGE_RECORDINGS_MAX_AGE_S: "604800"
