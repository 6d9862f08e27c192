#!/usr/bin/env python3
"""Hostile RTPS input for the multi-host tests (test_hostile.sh). Only ever run inside the
test's own network namespaces, aimed at the test's own 10.77.0.x hosts or 127.0.0.1 there.

  rtps_spray.py capture IFACE|any SECONDS OUT [MAX] RTPS datagrams seen on IFACE (AF_PACKET),
                                                     saved with their destination (for replay)
  rtps_spray.py killer HOST PORT[,PORT...]           the 84-byte datagram that aborts Fast DDS 2.9.1
  rtps_spray.py spray CAPTURE TARGETS COUNT SEED MAXSECONDS
        TARGETS = host:port,host:port,...  COUNT datagrams in all, at most MAXSECONDS:
        replays of captured datagrams to their original destination, mutated copies of them
        and of synthetic RTPS messages to every target, and the killer datagram.
Prints one summary line "sent=N replayed=R mutated=M killer=K seconds=S".
"""
import random, socket, struct, sys, time


def killer(prefix=b"\x01\x0f\xaa\xbb\xcc\xdd\xee\xff\x00\x11\x22\x33"):
    # RTPS header: 'RTPS', version 2.3, vendor 01.0f, 12-byte GUID prefix; then submessage id
    # 0x80 (vendor-specific), flags 0x01 (little endian), length 56, 56 zero bytes; then PAD.
    d = b"RTPS" + bytes([2, 3, 0x01, 0x0F]) + prefix[:12]
    d += bytes([0x80, 0x01]) + struct.pack("<H", 56) + bytes(56)
    d += bytes([0x01, 0x01]) + struct.pack("<H", 0)
    assert len(d) == 84
    return d


def synthetic(rng):
    """A plausible RTPS message: header + 1..4 submessages of known ids with random bodies."""
    d = b"RTPS" + bytes([2, rng.choice([1, 2, 3, 4, 5]), 0x01, rng.choice([0x0F, 0x10, 0x03])])
    d += bytes(rng.getrandbits(8) for _ in range(12))
    for _ in range(rng.randint(1, 4)):
        sid = rng.choice([0x01, 0x06, 0x07, 0x08, 0x09, 0x0C, 0x0D, 0x0E, 0x12, 0x13, 0x15, 0x16, 0x80])
        body = bytes(rng.getrandbits(8) for _ in range(rng.choice([0, 4, 8, 16, 24, 32, 56, 64])))
        d += bytes([sid, rng.choice([0x00, 0x01, 0x03, 0x05])]) + struct.pack("<H", len(body)) + body
    return d


def mutate(rng, d):
    b = bytearray(d)
    op = rng.randrange(6)
    if op == 0 and len(b) > 20:                        # bit flips past the header
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(20, len(b))] ^= 1 << rng.randrange(8)
    elif op == 1:                                      # truncation
        b = b[: rng.randrange(4, max(5, len(b)))]
    elif op == 2 and len(b) >= 24:                     # first submessage length: lie
        b[22:24] = struct.pack("<H", rng.choice([0, 1, 3, 0xFFFF, 0x7FFF, len(b), len(b) * 4]))
    elif op == 3 and len(b) >= 21:                     # first submessage id: anything
        b[20] = rng.randrange(256)
    elif op == 4:                                      # random tail
        b += bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 200)))
    else:                                              # header version/vendor garbage
        b[4:8] = bytes(rng.getrandbits(8) for _ in range(4))
    return bytes(b)


def capture(iface, seconds, out, maxn):
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))
    if iface != "any":
        s.bind((iface, 0))
    seen = set()
    s.settimeout(0.2)
    end = time.monotonic() + seconds
    n = 0
    with open(out, "wb") as f:
        while time.monotonic() < end and n < maxn:
            try:
                fr = s.recv(65535)
            except socket.timeout:
                continue
            if len(fr) < 14 + 20 + 8 or fr[12:14] != b"\x08\x00":
                continue
            ip = fr[14:]
            ihl = (ip[0] & 0x0F) * 4
            if ip[9] != 17 or (struct.unpack("!H", ip[6:8])[0] & 0x3FFF):   # UDP, unfragmented
                continue
            udp = ip[ihl:]
            payload = udp[8:]
            if not payload.startswith(b"RTPS"):
                continue
            dst = socket.inet_ntoa(ip[16:20])
            port = struct.unpack("!H", udp[2:4])[0]
            key = (dst, port, hash(payload))
            if key in seen:                            # a bridged frame is seen on two ports
                continue
            seen.add(key)
            f.write(struct.pack("<4sHI", socket.inet_aton(dst), port, len(payload)) + payload)
            n += 1
    print(f"captured={n}")


def load(path):
    out = []
    try:
        data = open(path, "rb").read()
    except OSError:
        return out
    i = 0
    while i + 10 <= len(data):
        a, port, n = struct.unpack("<4sHI", data[i : i + 10])
        out.append(((socket.inet_ntoa(a), port), data[i + 10 : i + 10 + n]))
        i += 10 + n
    return out


def spray(capfile, targets, count, seed, maxs):
    rng = random.Random(seed)
    caps = load(capfile)
    tg = [(h, int(p)) for h, p in (t.rsplit(":", 1) for t in targets.split(",") if t)]
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    t0 = time.monotonic()
    sent = rep = mut = kil = 0
    for i in range(count):
        if time.monotonic() - t0 > maxs:
            break
        r = rng.random()
        if caps and r < 0.25:                          # replay, unchanged, to its destination
            dst, d = rng.choice(caps)
            rep += 1
        elif r < 0.97:                                 # mutated capture / synthetic, any target
            base = rng.choice(caps)[1] if caps and rng.random() < 0.6 else synthetic(rng)
            d = mutate(rng, base)
            dst = rng.choice(tg)
            mut += 1
        else:
            d, dst = killer(), rng.choice(tg)
            kil += 1
        try:
            s.sendto(d, dst)
            sent += 1
        except OSError:
            pass
        if i % 200 == 199:
            time.sleep(0.01)                           # ~20k datagrams/s at most
    print(f"sent={sent} replayed={rep} mutated={mut} killer={kil} seconds={time.monotonic() - t0:.1f}")


def main():
    cmd = sys.argv[1]
    if cmd == "capture":
        capture(sys.argv[2], float(sys.argv[3]), sys.argv[4], int(sys.argv[5]) if len(sys.argv) > 5 else 5000)
    elif cmd == "killer":
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        n = 0
        for p in sys.argv[3].split(","):
            try:
                s.sendto(killer(), (sys.argv[2], int(p)))
                n += 1
            except OSError:
                pass
        print(f"killer datagrams sent={n}")
    elif cmd == "spray":
        spray(sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6]))
    else:
        sys.exit(f"unknown command {cmd}")


if __name__ == "__main__":
    main()
