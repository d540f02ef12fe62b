# A Poise dataset as a Kubernetes Indexed Job: pod i of 4 makes shard i/4 into /data/shard-i on a shared
# volume, then the merge Job (dataset-merge-job.yaml) joins them:
#   kubectl apply -f dataset-job.yaml
#   kubectl wait --for=condition=complete job/poise-dataset --timeout=24h
#   kubectl apply -f dataset-merge-job.yaml
# The image is any with the poise package installed (apt-get install ./poise_*.deb); the claim
# poise-data is a ReadWriteMany volume. Keep completions and SHARDS equal.
---
apiVersion: batch/v1
kind: Job
metadata:
  name: poise-dataset
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 8
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: shard
          image: poise:0.1.0
          env:
            - name: SHARDS
              value: "4"
            - name: DATA
              value: /data
            - name: DATASET_OPTIONS
              value: --scenes table,cantilever,balance,shelf --object cube --per-scene 800 --seed 0
          command: ["/bin/bash", "-c"]
          args:
            - >-
              exec poise --no-gui dataset $DATASET_OPTIONS --threads 2
              --shard "$JOB_COMPLETION_INDEX/$SHARDS" --out "$DATA/shard-$JOB_COMPLETION_INDEX"
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: poise-data
