# DNV-ST-0111 Level 3 of the bundled shuttle tanker as a Kubernetes Indexed Job: each pod is
# one shard of the (case, direction) tracks (JOB_COMPLETION_INDEX counts from 0, shards from
# 1), all writing into one ReadWriteMany volume. Image: deploy/Dockerfile, pushed to your
# registry. Two parameters, filled in with envsubst (gettext):
#   HOLDFAST_IMAGE   the image, with its registry: registry.example.org/dp/holdfast:0.1.0
#   STORAGE_CLASS    a storage class of your cluster that offers ReadWriteMany (NFS, CephFS)
#   HOLDFAST_IMAGE=... STORAGE_CLASS=... envsubst < deploy/kubernetes/capability-level3-job.yaml | kubectl apply -f -
# When the Job completes, merge on any pod or machine with the volume mounted:
#   holdfast report /results/capability-level3
# A failed pod is retried (backoffLimitPerIndex) and skips the runs already finished.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: holdfast-results
spec:
  storageClassName: ${STORAGE_CLASS}
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 2Gi          # verdicts only; recordings would need ~96 MB per 3-h run
---
apiVersion: batch/v1
kind: Job
metadata:
  name: holdfast-level3
spec:
  completionMode: Indexed
  completions: 60
  parallelism: 20
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: ${HOLDFAST_IMAGE}
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec holdfast capability --level 3 --out /results/capability-level3
              --seeds 3 --verdicts-only --threads 2
              --shard $((JOB_COMPLETION_INDEX + 1))/60
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: holdfast-results
