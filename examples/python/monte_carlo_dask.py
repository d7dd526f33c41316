"""Will it be caught? The base case's Monte Carlo on a Dask cluster.

The samples of `relay run examples/base_case_dispersion.relay --samples N --seed S` are
split into shards (sample i belongs to shard i mod K, and draws from its own random stream,
so the shards together are exactly the unsharded run); each shard runs on a worker, and
`relay.merge_monte_carlo` joins them. The result is set against the linear analysis.

    pip install ./python[dask]
    python examples/python/monte_carlo_dask.py --samples 100000 --shards 8
    python examples/python/monte_carlo_dask.py --address tcp://scheduler:8786

On a real cluster every worker needs the relay package (the same wheel) and the script
at the same path.
"""

import argparse
import json
import pathlib
import time

from dask.distributed import Client, LocalCluster

HERE = pathlib.Path(__file__).resolve().parent
SCRIPT = HERE.parent / "base_case_dispersion.relay"


def shard(k: int, n: int, samples: int, seed: int, script: str) -> dict:
    """Shard k of n: the run's whole JSON (what `relay run --json` prints)."""
    import relay

    return relay.run(script, samples=samples, seed=seed, shard=(k, n)).data


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--address", help="a running Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers")
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--shards", type=int, default=4)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="monte_carlo_dask.json", help="the merged Monte Carlo")
    args = ap.parse_args()

    import relay

    if args.address:
        client, cluster = Client(args.address), None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    t0 = time.perf_counter()
    futures = [
        client.submit(shard, k, args.shards, args.samples, args.seed, str(SCRIPT), pure=True)
        for k in range(1, args.shards + 1)
    ]
    parts = client.gather(futures)
    elapsed = time.perf_counter() - t0
    client.close()
    if cluster is not None:
        cluster.close()

    class Shard:  # what merge_monte_carlo reads: a run's data
        def __init__(self, data):
            self.data = data

    merged = relay.merge_monte_carlo([Shard(p) for p in parts])
    linear = parts[0]["dispersion"]
    print(f"{merged['samples']} samples in {args.shards} shards, {elapsed:.1f} s")
    print("catch   linear pickup   sampled pickup [95 % interval]")
    for lin, mc in zip(linear["throws"], merged["throws"]):
        p = (lin.get("correction") or lin)["pickup"]
        lo, hi = mc["pickup_interval"]
        print(f"{lin['payload']} {lin['op']}    {100 * p:7.2f} %      "
              f"{100 * mc['pickup']:7.2f} % [{100 * lo:.2f}, {100 * hi:.2f}]")
    print(f"mission: linear {100 * (linear.get('pickup_corrected') or linear['pickup']):.2f} %, "
          f"sampled {100 * merged['pickup']:.2f} %")
    pathlib.Path(args.out).write_text(json.dumps(merged, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
