# The last step of dataset-job.yaml: joins the shards on the shared volume into /data/dataset.
---
apiVersion: batch/v1
kind: Job
metadata:
  name: poise-dataset-merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: merge
          image: poise:0.1.0
          env:
            - name: DATA
              value: /data
          command: ["/bin/bash", "-c"]
          args:
            - exec poise --no-gui dataset merge --out "$DATA/dataset" "$DATA"/shard-*
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: poise-data
