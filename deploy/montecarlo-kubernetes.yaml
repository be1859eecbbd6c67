# A 10⁶-sample Monte Carlo as a Kubernetes Indexed Job: one shard per completion index, each
# one process, the parts on a shared volume. Build an image holding the naive-control binary and
# the study file (e.g. FROM debian:stable-slim, COPY target/release/naive-control /usr/local/bin/),
# then:
#   kubectl apply -f deploy/montecarlo-kubernetes.yaml
#   kubectl wait --for=condition=complete job/naive-control-mc --timeout=24h
#   # on the volume: naive-control merge all.jsonl parts/part-*.jsonl
apiVersion: batch/v1
kind: Job
metadata:
  name: naive-control-mc
spec:
  completionMode: Indexed
  completions: 100          # the shards; keep equal to SHARDS below
  parallelism: 20
  backoffLimit: 10
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: naive-control:latest
          resources:
            requests: { cpu: "2", memory: 2Gi }
          env:
            - { name: SHARDS, value: "100" }
            - { name: SAMPLES, value: "1000000" }
          command: ["/bin/sh", "-c"]
          args:
            - >-
              naive-control montecarlo /study/uncertain-mass-delay.toml
              --samples "$SAMPLES" --shard "$JOB_COMPLETION_INDEX/$SHARDS"
              > /parts/.part-$JOB_COMPLETION_INDEX.jsonl.tmp &&
              mv /parts/.part-$JOB_COMPLETION_INDEX.jsonl.tmp /parts/part-$JOB_COMPLETION_INDEX.jsonl
          volumeMounts:
            - { name: parts, mountPath: /parts }
      volumes:
        - name: parts
          persistentVolumeClaim: { claimName: naive-control-parts }
