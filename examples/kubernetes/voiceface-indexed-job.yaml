# A Kubernetes Indexed Job that renders a batch in 4 shards: pod I runs
# `voiceface batch ... --shard I/4` (I = JOB_COMPLETION_INDEX) and writes its report beside
# the outputs. Inputs and outputs are on a shared volume (a ReadWriteMany claim named
# voiceface-data, the speech under in/, the videos and reports under out/).
# Keep completions, parallelism and SHARDS equal. See docs/batch.md.
#   kubectl apply -f examples/kubernetes/voiceface-indexed-job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: voiceface-batch
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  # A shard that fails for a reason that would not change on a retry (2 usage, 3 bad
  # input, 4 output not writable, 5 some inputs failed: see the report) is not retried;
  # any other failure (a node lost, a pod evicted) is retried once.
  backoffLimitPerIndex: 1
  podFailurePolicy:
    rules:
      - action: FailIndex
        onExitCodes:
          containerName: voiceface
          operator: In
          values: [2, 3, 4, 5]
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: voiceface
          # An image with voiceface on PATH and its Debian 12 libraries (.ci/install-deps);
          # the project publishes none.
          image: voiceface:latest
          env:
            - name: SHARDS
              value: "4"
            - name: OMP_NUM_THREADS
              value: "1"
          command: ["sh", "-c"]
          args:
            - >-
              exec voiceface batch /data/in --out-dir /data/out
              --shard "$JOB_COMPLETION_INDEX/$SHARDS"
              --report "/data/out/report-$JOB_COMPLETION_INDEX.csv"
              --jobs 2 --threads 2
          # --jobs and --threads as the CPUs asked for: a container sees every core of
          # its node, and voiceface would take them all.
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
            claimName: voiceface-data
