# An `hrc sweep` as an Indexed Job: pod $JOB_COMPLETION_INDEX runs line index + 1 of the job
# list, which a ConfigMap made from the sweep's folder holds beside the variants:
#   hrc sweep pipelines/default.toml --seeds 1..9 --push --out sweeps/seeds
#   kubectl create configmap hrc-sweep --from-file=sweeps/seeds
#   kubectl apply -f deploy/k8s/sweep.yaml      # completions = lines of jobs.txt
# Each run pulls from the remote store what is already made and pushes what it makes.
apiVersion: batch/v1
kind: Job
metadata:
  name: hrc-sweep
  labels:
    app.kubernetes.io/name: hrc
    app.kubernetes.io/component: sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 1
  template:
    spec:
      restartPolicy: Never
      volumes:
        - name: sweep
          configMap:
            name: hrc-sweep
      containers:
        - name: variant
          image: hrc:0.1.0
          workingDir: /work
          command: ["/bin/sh", "-c"]
          # The job list names the variants by their path when the sweep was written
          # (sweeps/seeds/…); the ConfigMap is mounted there.
          args:
            - >-
              line=$(sed -n "$((JOB_COMPLETION_INDEX + 1))p" sweeps/seeds/jobs.txt) &&
              set -- $line && shift &&
              exec hrc --models /tmp/models "$@"
          volumeMounts:
            - name: sweep
              mountPath: /work/sweeps/seeds
          env:
            - name: HRC_REMOTE
              value: s3://hrc-store/models
          envFrom:
            - secretRef:
                name: hrc-store
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
