apiVersion: apps/v1
kind: Deployment
metadata:
  name: nudge
  labels: {app.kubernetes.io/name: nudge}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: nudge}
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxUnavailable: 0, maxSurge: 1}
  template:
    metadata:
      labels: {app.kubernetes.io/name: nudge}
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9090"
    spec:
      # preStop (5 s, so that endpoints drop the pod first) + NUDGE_GRACE (20 s) + the supervisor's kill
      # margin (5 s) = 30 s
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      # the models reach the pod as an image: the init container copies the model image's verified serving
      # subset (deploy/models.Dockerfile, tagged by its manifests' digest) into an emptyDir, which the server
      # mounts read-only and verifies again at start (manifest and every file's sha256). A model update is a
      # new tag here: a rolling update, and `kubectl rollout undo` goes back (docs/deploy.md)
      initContainers:
        - name: models
          image: nudge-models:34f1b2f10a15
          imagePullPolicy: IfNotPresent
          resources:
            requests: {cpu: 100m, memory: 32Mi}
            limits: {cpu: "1", memory: 64Mi, ephemeral-storage: 64Mi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: models, mountPath: /mnt/models}
      containers:
        - name: nudge
          image: nudge:0.1.0
          imagePullPolicy: IfNotPresent
          envFrom:
            - configMapRef: {name: nudge-flags}
          ports:
            - {name: grpc, containerPort: 50051, protocol: TCP}
            - {name: metrics, containerPort: 9090, protocol: TCP}
          startupProbe:
            grpc: {port: 50051}
            periodSeconds: 1
            failureThreshold: 60
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc: {port: 50051}
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          lifecycle:
            preStop:
              sleep: {seconds: 5}
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {cpu: "2", memory: 2Gi, ephemeral-storage: 3Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: models, mountPath: /models, readOnly: true}
            - {name: recordings, mountPath: /recordings}
            - {name: tmp, mountPath: /tmp}
      volumes:
        # filled by the init container (26 MB for both domains and the sentence encoder)
        - name: models
          emptyDir: {sizeLimit: 256Mi}
        # per pod; NUDGE_RECORDINGS_MAX_BYTES keeps it below the limit
        - name: recordings
          emptyDir: {sizeLimit: 2Gi}
        - name: tmp
          emptyDir: {medium: Memory, sizeLimit: 64Mi}
