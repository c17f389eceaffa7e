# Training in the cluster: the training image (deploy/Dockerfile, target train: torch CPU) trains both domains
# and the sentence encoder, stages the verified serving subset (deploy/stage_models.py) as
# /out/<models-version>/ on the nudge-training volume and names it in /out/LATEST. Publishing that directory as
# the model image the Deployment's init container copies is `ARTIFACTS=<that directory> bash deploy/image.sh
# models` where the volume is readable (docs/deploy.md: From training to a rollout).
#   kubectl apply -f deploy/k8s/training-job.yaml && kubectl wait --for=condition=complete job/nudge-train --timeout=2h
apiVersion: batch/v1
kind: Job
metadata:
  name: nudge-train
  labels: {app.kubernetes.io/name: nudge, app.kubernetes.io/component: training}
spec:
  backoffLimit: 1
  # a full run is ~15 min on 2 cores; far beyond that something is wrong
  activeDeadlineSeconds: 7200
  ttlSecondsAfterFinished: 604800
  template:
    metadata:
      labels: {app.kubernetes.io/name: nudge, app.kubernetes.io/component: training}
    spec:
      restartPolicy: Never
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: train
          image: nudge-train:0.1.0
          imagePullPolicy: IfNotPresent
          command: ["/bin/sh", "-ec"]
          # a run's whole output (report, ablation, training.rrd) stays in the pod's scratch; only the
          # verified serving subset is kept, under its version, and a version already there is kept as it is
          args:
            - |
              nudge train all --out /scratch/run --no-progress
              nudge train text --out /scratch/run
              python /opt/nudge/share/stage_models.py /scratch/run /scratch/serving > /scratch/staged
              version=$(tail -n 1 /scratch/staged)
              if [ ! -d "/out/$version" ]; then
                cp -R /scratch/serving "/out/.$version.partial" && mv "/out/.$version.partial" "/out/$version"
              fi
              echo "$version" > /out/.LATEST.partial && mv /out/.LATEST.partial /out/LATEST
              echo "models $version in /out/$version"
          resources:
            requests: {cpu: "2", memory: 4Gi}
            limits: {cpu: "2", memory: 8Gi, ephemeral-storage: 8Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: out, mountPath: /out}
            - {name: scratch, mountPath: /scratch}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: out
          persistentVolumeClaim: {claimName: nudge-training}
        - name: scratch
          emptyDir: {sizeLimit: 4Gi}
        - name: tmp
          emptyDir: {sizeLimit: 1Gi}
---
# Where the training Job keeps each version's serving subset (~26 MB a version). One writer at a time:
# ReadWriteOnce, which every storage class offers.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: nudge-training
  labels: {app.kubernetes.io/name: nudge, app.kubernetes.io/component: training}
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests: {storage: 1Gi}
