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
        - name: models
          persistentVolumeClaim: {claimName: nudge-models, readOnly: true}
        # per pod; NUDGE_RECORDINGS_MAX_BYTES keeps it below the limit
        - name: recordings
          emptyDir: {sizeLimit: 2Gi}
        - name: tmp
          emptyDir: {medium: Memory, sizeLimit: 64Mi}
