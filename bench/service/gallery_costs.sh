#!/bin/bash
# docs/benchmarks.md: Engine costs on a large gallery through mpuface serve: start-up
# (load + upload), identify (cascade), enroll and remove (re-preparing the matcher).
B=${B:-build/bin}
P=${PROBES:?set PROBES to a folder with cara1_frontal2.ply, cara2_frontal2.ply, cara3_sonrisa.ply, cara5_frontal1.ply}
t0=$(date +%s.%N)
$B/mpuface serve --gallery ${GALLERY:?set GALLERY to a gallery file (it is changed: use a copy)} --listen 127.0.0.1:0 > big.out 2> big.err &
PID=$!
for i in $(seq 600); do grep -q listening big.out && break; sleep 0.1; done
t1=$(date +%s.%N); echo "startup_s $(echo "$t1 - $t0" | bc)"; cat big.out
PORT=$(sed -n 's/.*127.0.0.1:\([0-9]*\).*/\1/p' big.out | head -1)
grep VmRSS /proc/$PID/status
U=http://127.0.0.1:$PORT
for f in cara1_frontal2 cara2_frontal2 cara3_sonrisa; do
  curl -s -H 'Content-Type: application/ply' --data-binary @$P/$f.ply "$U/v1/identify?k=3" | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); print("identify", [ (c["subject"], round(c["score"],3)) for c in d["candidates"]], d["templates"], {k: round(v) for k,v in d["ms"].items()})'
done
for s in new1 new2; do
  /usr/bin/time -f "enroll wall %e s" curl -s -X PUT -H 'Content-Type: application/ply' --data-binary @$P/cara5_frontal1.ply $U/v1/subjects/$s/templates; echo
done
/usr/bin/time -f "remove wall %e s" curl -s -X DELETE $U/v1/subjects/new1; echo
grep VmRSS /proc/$PID/status
kill -TERM $PID; wait $PID
grep -E "PUT|DELETE" big.err | tail -4
