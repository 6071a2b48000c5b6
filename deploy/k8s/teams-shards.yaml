# The team study as a Kubernetes Indexed Job: pod $JOB_COMPLETION_INDEX runs shard
# `$JOB_COMPLETION_INDEX/4` and pushes it to the shared remote store; teams-merge.yaml runs
# after it completes:
#   kubectl apply -f deploy/k8s/teams-shards.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/hrc-teams-shards
#   kubectl apply -f deploy/k8s/teams-merge.yaml
# The image is one you build with the hrc binary and this repository's pipelines/ in /work;
# credentials for the store come from the secret `hrc-store` (AWS_ACCESS_KEY_ID,
# AWS_SECRET_ACCESS_KEY, …), never from the manifest. Set POLICY and SVTNN to the ids pushed.
apiVersion: batch/v1
kind: Job
metadata:
  name: hrc-teams-shards
  labels:
    app.kubernetes.io/name: hrc
    app.kubernetes.io/component: teams-shard
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: hrc:0.1.0
          workingDir: /work
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec hrc --quiet --models /tmp/models teams
              --pipeline pipelines/default.toml --policy "$POLICY" --svtnn "$SVTNN"
              --shard "$JOB_COMPLETION_INDEX/4" --push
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
              cpu: "2"
              memory: 2Gi
            limits:
              memory: 4Gi
