# The team study from the shards of teams-shards.yaml (apply it once that Job is complete):
# `hrc teams merge --shards 4`, pushed to the shared remote store.
apiVersion: batch/v1
kind: Job
metadata:
  name: hrc-teams-merge
  labels:
    app.kubernetes.io/name: hrc
    app.kubernetes.io/component: teams-merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: hrc:0.1.0
          workingDir: /work
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec hrc --models /tmp/models teams merge --shards 4
              --pipeline pipelines/default.toml --policy "$POLICY" --svtnn "$SVTNN" --push
          env:
            - name: HRC_REMOTE
              value: s3://hrc-store/models
            - name: POLICY
              value: e894986d36bcca84
            - name: SVTNN
              value: 6f7b16d214d3a169
          envFrom:
            - secretRef:
                name: hrc-store
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
