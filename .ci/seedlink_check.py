"""An independent SeedLink client beside the gateway in `.ci/e2e-station.sh`.

EarthScope's `seedlink-client` (PyPI) reads the SeedLink server the test starts; its
miniSEED records are decoded by libmseed (through `pymseed`), so neither the SeedLink side
nor the decoding shares code with `generator device listen` (seedlink-rs-client and the generator's
own miniSEED reader).

    seedlink_check.py collect HOST:PORT NET_STA SEL[,SEL] OUT.jsonl [--until-closed]
                              [--expect F.mseed]
        one JSON line per packet: sequence number, stream, record start (ns), sample
        count, the decoded samples and the payload's SHA-256; --until-closed: until the
        server drops the connection (the server killed mid-stream); --expect: until every
        record of F.mseed has arrived (fails after 20 s without data)
    seedlink_check.py compare --live L.jsonl --full F.jsonl --mseed F.mseed
                              --counts COUNTS --channels ID1,ID2 --start-utc-us US
                              --gateway-err LISTEN.err --gateway-jsonl LISTEN.jsonl
        fails (exit code 1, every difference listed) unless the packets read after the
        restart are the records of F.mseed, each once, the decoded samples per stream are
        the columns of COUNTS, the packets read before the kill are the same packets under
        the same sequence numbers, and the gateway took as many records and samples as
        this client read and resumed after a packet this client read.

The protocol is pinned to SeedLink 3.1: over 4.0 this client ends STATION, SELECT and DATA
with a bare CR, and seedlink-rs-server (which reads commands up to LF) never answers.
"""

import argparse
import hashlib
import json
import re
import sys


def packet_line(pkt):
    rec = pkt.record()  # the client's parse (headers only)
    rec.unpack_data()
    return {
        "seq": pkt.seqnum,
        "station": pkt.station_id,
        "source": rec.sourceid,
        "start_ns": rec.starttime,
        "rate_hz": rec.samprate,
        "samples": rec.samplecnt,
        "data": [int(x) for x in rec.datasamples],
        "sha256": hashlib.sha256(pkt.payload).hexdigest(),
    }


def file_records(path):
    """SHA-256 of each 512-byte record of a miniSEED file, in file order."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) % 512:
        sys.exit(f"seedlink_check: {path}: {len(data)} bytes, not whole 512-byte records")
    return [hashlib.sha256(data[k : k + 512]).hexdigest() for k in range(0, len(data), 512)]


def collect(a):
    from seedlink_client import Protocol, SeedLink, SeedLinkError

    host, _, port = a.server.rpartition(":")
    want = set(file_records(a.expect)) if a.expect else None
    sl = SeedLink(host, int(port), timeout=10, protocol=Protocol.V3, idle_timeout=20)
    try:
        sl.connect()
    except SeedLinkError as e:
        sys.exit(f"seedlink_check: cannot connect to {a.server}: {e}")
    sl.add_stream(a.station, a.select.split(","))
    n = 0
    with open(a.out, "w") as out:
        try:
            for pkt in sl.collect(reconnect=False):
                out.write(json.dumps(packet_line(pkt), sort_keys=True) + "\n")
                out.flush()
                n += 1
                if want is not None:
                    want.discard(hashlib.sha256(pkt.payload).hexdigest())
                    if not want:
                        break
        except SeedLinkError as e:
            if want is not None:
                sys.exit(f"seedlink_check: {len(want)} records never arrived ({e})")
            print(f"seedlink_check: {n} packets until the server closed ({e})", file=sys.stderr)
        finally:
            sl.close()


def read_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def compare(a):
    errors = []
    full = read_jsonl(a.full)
    live = read_jsonl(a.live)
    records = file_records(a.mseed)
    channels = a.channels.split(",")

    # every record of the file served once, in increasing sequence numbers
    seqs = [p["seq"] for p in full]
    if seqs != sorted(set(seqs)):
        errors.append(f"sequence numbers not strictly increasing: {seqs}")
    got = [p["sha256"] for p in full]
    missing = [k for k, h in enumerate(records) if h not in got]
    if missing:
        errors.append(f"records of {a.mseed} never served (file order): {missing}")
    extra = [p["seq"] for p in full if p["sha256"] not in records]
    if extra:
        errors.append(f"packets that are no record of {a.mseed}: {extra}")
    if len(got) != len(set(got)):
        errors.append("a record was served twice")

    # per stream: contiguous records from the start time, samples equal to the counts
    with open(a.counts) as f:
        cols = list(zip(*[[int(x) for x in line.split(",")] for line in f if line.strip()]))
    decoded = []
    for c, cid in enumerate(channels):
        src = "FDSN:" + "_".join(cid.split(".")[:3]) + "_" + "_".join(cid.split(".")[3])
        pk = sorted((p for p in full if p["source"] == src), key=lambda p: p["start_ns"])
        if not pk:
            errors.append(f"{cid}: no packet")
            continue
        if pk[0]["start_ns"] != a.start_utc_us * 1000:
            errors.append(f"{cid}: first record at {pk[0]['start_ns']} ns, not {a.start_utc_us} us")
        t = pk[0]["start_ns"]
        for p in pk:
            step = round(1e9 / p["rate_hz"])
            if p["start_ns"] != t:
                errors.append(f"{cid}: packet {p['seq']} starts at {p['start_ns']} ns, not {t}")
            if len(p["data"]) != p["samples"]:
                errors.append(f"{cid}: packet {p['seq']}: {len(p['data'])} of {p['samples']} samples decoded")
            t = p["start_ns"] + p["samples"] * step
        data = [x for p in pk for x in p["data"]]
        decoded.append(len(data))
        want = list(cols[c]) if c < len(cols) else []
        if data != want:
            k = next((i for i, (x, y) in enumerate(zip(data, want)) if x != y), min(len(data), len(want)))
            errors.append(f"{cid}: {len(data)} samples decoded, {len(want)} counts; first difference at sample {k}")
    in_full = {p["seq"]: p["sha256"] for p in full}
    samples = min(decoded, default=0)

    # before the kill: the same packets under the same sequence numbers
    if not live:
        errors.append("no packet read before the server was killed")
    for p in live:
        if in_full.get(p["seq"]) != p["sha256"]:
            errors.append(f"packet {p['seq']} read before the kill is not packet {p['seq']} after the restart")

    # the gateway: as many records and samples, resumed after a packet this client read
    with open(a.gateway_err) as f:
        err = f.read()
    key = ".".join(channels[0].split(".")[:2])
    m = re.search(rf"listen: {re.escape(key)}: (\d+) records, (\d+) samples evaluated, (\d+) gap samples, "
                  rf"(\d+) repeated samples dropped, (\d+) records refused", err)
    if not m:
        errors.append(f"no summary of {key} in {a.gateway_err}")
    else:
        rec, ev, gap, rep, ref = map(int, m.groups())
        if rec != len(full):
            errors.append(f"the gateway took {rec} records, this client read {len(full)}")
        if ev != samples:
            errors.append(f"the gateway evaluated {ev} samples, this client decoded {samples} per channel")
        if gap or rep or ref:
            errors.append(f"the gateway had {gap} gap samples, {rep} repeated samples, {ref} refused records")
    resumed = [int(q) for q in re.findall(rf"resuming {re.escape(key)} after packet (\d+)", err)]
    if not resumed:
        errors.append("the gateway never resumed")
    for q in resumed:
        if q not in in_full:
            errors.append(f"the gateway resumed after packet {q}, which this client never read")
    tb = [j["message"] for j in read_jsonl(a.gateway_jsonl) if j["message"].get("type") == "time_base"]
    if not tb or {t["utc_us"] for t in tb} != {a.start_utc_us}:
        errors.append(f"the gateway's time base {sorted({t['utc_us'] for t in tb})} is not {a.start_utc_us}")

    for e in errors:
        print(f"seedlink_check: {e}", file=sys.stderr)
    if errors:
        sys.exit(1)
    print(f"seedlink_check: seedlink-client read {len(full)} packets ({len(live)} before the kill), "
          f"the records of {a.mseed.rsplit('/', 1)[-1]} with {samples} samples per channel equal to the counts; "
          f"the gateway took the same records and resumed after packet {resumed[0]}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("collect")
    c.add_argument("server")
    c.add_argument("station")
    c.add_argument("select")
    c.add_argument("out")
    g = c.add_mutually_exclusive_group(required=True)
    g.add_argument("--until-closed", action="store_true")
    g.add_argument("--expect")
    k = sub.add_parser("compare")
    for name in ["live", "full", "mseed", "counts", "channels", "gateway-err", "gateway-jsonl"]:
        k.add_argument(f"--{name}", required=True)
    k.add_argument("--start-utc-us", type=int, required=True)
    a = p.parse_args()
    collect(a) if a.cmd == "collect" else compare(a)


if __name__ == "__main__":
    main()
