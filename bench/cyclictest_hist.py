"""cyclictest's histogram output (-h N -q) as percentiles [us] and its minimum, for the benchmarks
that compare with it (bench/latency.sh, bench/peers.sh)."""


def percentiles(path):
    hist, overflow, mx, mn = {}, 0, 0, 0
    for line in open(path):
        if line.startswith("# Min Latencies:"):
            mn = int(line.split(":")[1])
        elif line.startswith("# Max Latencies:"):
            mx = int(line.split(":")[1])
        elif line.startswith("# Histogram Overflows:"):
            overflow = int(line.split(":")[1])
        elif line[:1].isdigit():
            us, count = line.split()[:2]
            hist[int(us)] = int(count)
    total = sum(hist.values()) + overflow

    def pct(q):
        rank, cum = q * total, 0
        for us in sorted(hist):
            cum += hist[us]
            if cum >= rank:
                return float(us)
        return float(mx)

    return {"p50": pct(0.5), "p99": pct(0.99), "p999": pct(0.999), "max": float(mx), "min": float(mn), "samples": total}
