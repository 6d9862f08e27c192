#!/usr/bin/env python3
"""What the DDS traffic between the test's hosts shows to a listener on the wire
(test_secure.sh). Only ever run inside the test's own network namespaces.

  wire_scan.py capture IFACE SECONDS OUT MAXMB SRC[,SRC...]
      Every IPv4/UDP datagram on IFACE (AF_PACKET) sent from one of the SRC addresses, saved as
      rtps_spray.py saves captures (destination, port, payload; an IP fragment is saved whole
      with port 0 and reassembled by scan), until SECONDS, MAXMB or SIGTERM.
      Prints "captured=N bytes=B kernel_drops=D" (D: frames the socket could not keep).
  wire_scan.py scan CAPTURE PATTERNS
      PATTERNS: one pattern per line, "topic TEXT" or "point HEX". Prints one line
      "SCAN datagrams=N rtps=R protected=P handshake=H topic_hits=T handshake_topic_hits=HT
       point_hits=X point_patterns_found=F/K"
      protected: RTPS messages wrapped in SRTPS_PREFIX (rtps_protection); handshake: messages
      carrying a DATA/DATA_FRAG of the stateless authentication writer (0x000201c3), which DDS
      Security sends in the clear by design (certificate, permissions document, nonces); topic
      hits are counted outside them, handshake_topic_hits inside them (the signed permissions
      document names the topics its holder may use; it is public, not secret).
"""
import signal, socket, struct, sys, time

SOL_PACKET = 263
PACKET_STATISTICS = 6
STATELESS_WRITER = bytes([0x00, 0x02, 0x01, 0xC3])


def capture(iface, seconds, out, maxmb, srcs):
    src = {socket.inet_aton(a) for a in srcs.split(",") if a}
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 64 << 20)
    s.bind((iface, 0))
    s.settimeout(0.2)
    end = time.monotonic() + seconds
    n = nbytes = 0
    frags = 0
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))   # ends the capture, prints the counts
    with open(out, "wb") as f:
        while time.monotonic() < end and nbytes < maxmb << 20 and not stop:
            try:
                fr = s.recv(65535)
            except (socket.timeout, InterruptedError):
                continue
            if len(fr) < 42 or fr[12:14] != b"\x08\x00":
                continue
            ip = fr[14:]
            if ip[9] != 17 or ip[12:16] not in src:
                continue
            if struct.unpack("!H", ip[6:8])[0] & 0x3FFF:   # an IP fragment: the whole packet,
                frags += 1                                     # port 0 (scan reassembles)
                payload = ip[:struct.unpack("!H", ip[2:4])[0]]
                port = 0
            else:
                udp = ip[(ip[0] & 0x0F) * 4:]
                payload = udp[8:]
                port = struct.unpack("!H", udp[2:4])[0]
            f.write(struct.pack("<4sHI", ip[16:20], port, len(payload)) + payload)
            n += 1
            nbytes += len(payload)
    stats = s.getsockopt(SOL_PACKET, PACKET_STATISTICS, 8)
    _, drops = struct.unpack("II", stats)
    print(f"captured={n} bytes={nbytes} ip_fragments={frags} kernel_drops={drops}")


def load(path):
    """UDP payloads of the capture; IP fragments (port 0 records) reassembled into datagrams."""
    data = open(path, "rb").read()
    frags = {}
    i = 0
    while i + 10 <= len(data):
        _, port, n = struct.unpack("<4sHI", data[i:i + 10])
        rec = data[i + 10:i + 10 + n]
        i += 10 + n
        if port != 0:
            yield rec
            continue
        ihl = (rec[0] & 0x0F) * 4
        ff = struct.unpack("!H", rec[6:8])[0]
        key = (rec[12:20], rec[4:6])
        parts = frags.setdefault(key, {})
        parts[(ff & 0x1FFF) * 8] = (rec[ihl:], bool(ff & 0x2000))
        # complete: contiguous from 0 up to a last fragment (MF clear)
        off, whole = 0, b""
        while off in parts:
            chunk, more = parts[off]
            whole += chunk
            off += len(chunk)
            if not more:
                del frags[key]
                yield whole[8:]   # without the UDP header
                break


def submessages(d):
    """(id, flags, body) of an RTPS message; stops at a malformed length."""
    i = 20
    while i + 4 <= len(d):
        sid, flags = d[i], d[i + 1]
        n = struct.unpack("<H" if flags & 1 else ">H", d[i + 2:i + 4])[0]
        body = d[i + 4:i + 4 + n] if n else d[i + 4:]
        yield sid, flags, body
        if n == 0:
            break
        i += 4 + n


def scan(cap, patterns):
    topics, points = [], []
    for line in open(patterns):
        kind, _, val = line.rstrip("\n").partition(" ")
        if kind == "topic":
            topics.append(val.encode())
        elif kind == "point":
            points.append(bytes.fromhex(val))
    n = rtps = prot = hs = th = hth = ph = 0
    found = set()
    for d in load(cap):
        n += 1
        is_hs = False
        if d.startswith(b"RTPS"):
            rtps += 1
            subs = list(submessages(d))
            if subs and subs[0][0] == 0x33:
                prot += 1
            for sid, _, body in subs:
                if sid in (0x15, 0x16) and len(body) >= 12 and body[8:12] == STATELESS_WRITER:
                    is_hs = True
        hs += is_hs
        for t in topics:
            c = d.count(t)
            if is_hs:
                hth += c
            else:
                th += c
        for k, p in enumerate(points):
            if p in d:
                ph += 1
                found.add(k)
    print(f"SCAN datagrams={n} rtps={rtps} protected={prot} handshake={hs} topic_hits={th} "
          f"handshake_topic_hits={hth} point_hits={ph} point_patterns_found={len(found)}/{len(points)}")


def main():
    if sys.argv[1] == "capture":
        capture(sys.argv[2], float(sys.argv[3]), sys.argv[4], int(sys.argv[5]), sys.argv[6])
    elif sys.argv[1] == "scan":
        scan(sys.argv[2], sys.argv[3])
    else:
        sys.exit(f"unknown command {sys.argv[1]}")


if __name__ == "__main__":
    main()
