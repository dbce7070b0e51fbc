#!/bin/bash
# docs/benchmarks.md: mpuface serve on a 30-subject built-in gallery, identify at 1, 4
# and 16 connections with batching on (--max-batch 64) and off (1), then health latency.
# Writes load_<batch>.json and health_<batch>.json in the current folder.
set -e
B=${B:-build/bin}  # the folder of the binaries, relative to the current folder
[ -f g30.db ] || { $B/mpuface synth --subjects 30 --seed 11 --format ply --categories frontal1,frontal2 --out g30 >/dev/null; $B/mpuface enroll --gallery g30.db --manifest g30/manifest.csv >/dev/null 2>&1; }
for BATCH in 64 1; do
  $B/mpuface serve --gallery g30.db --listen 127.0.0.1:0 --max-batch $BATCH > serve_$BATCH.out 2> serve_$BATCH.err &
  PID=$!
  for i in $(seq 50); do grep -q listening serve_$BATCH.out && break; sleep 0.2; done
  PORT=$(sed -n 's/.*127.0.0.1:\([0-9]*\).*/\1/p' serve_$BATCH.out | head -1)
  $B/mpuface_load --url http://127.0.0.1:$PORT --endpoint identify --scan g30/cara1_frontal2.ply --k 10 --connections 1,4,16 --duration-s 10 --server-pid $PID --json > load_$BATCH.json
  $B/mpuface_load --url http://127.0.0.1:$PORT --endpoint health --connections 1 --requests 200 --json > health_$BATCH.json
  kill -TERM $PID; wait $PID || true
done
