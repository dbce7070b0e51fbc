#!/usr/bin/env python3
"""slow_clients.py PORT N SECONDS: N connections that send a request's header a byte a second."""
import socket, sys, time
port, n, secs = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
line = b"GET /v1/health HTTP/1.1\r\nHost: x\r\nX-Slow: " + b"z" * 4096
socks = []
for _ in range(n):
    try:
        s = socket.create_connection(("127.0.0.1", port)); s.sendall(b"G"); socks.append(s)
    except OSError:
        pass
end = time.time() + secs; i = 1
while time.time() < end:
    for s in list(socks):
        try: s.sendall(line[i:i + 1])
        except OSError: socks.remove(s)
    i += 1; time.sleep(1)
print(f"slow clients: {n} opened, {len(socks)} still open after {secs:.0f} s", file=sys.stderr)
