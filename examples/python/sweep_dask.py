"""A design sweep on a Dask cluster: network spacing (the departure delta-v between
neighbouring stations) against payload mass, for the thesis's five-station network.

Each grid point is one `relay.run` of examples/spacing_grid.relay with its two `let`
constants overridden; points are independent, so they spread over the cluster's workers.
The costs are gathered into a pandas DataFrame, written as CSV, and drawn as a map.

    pip install ./python[dask]        # relay, dask[distributed], pandas, matplotlib
    python examples/python/sweep_dask.py                       # a LocalCluster here
    python examples/python/sweep_dask.py --address tcp://scheduler:8786   # a real cluster

On a real cluster every worker needs the relay package installed (the same wheel) and
the script at the same path. The same `point` function runs on Ray, through
`ray.util.dask.enable_dask_on_ray()` or `ray.remote(point)`.
"""

import argparse
import pathlib
import time

import numpy as np
import pandas as pd
from dask.distributed import Client, LocalCluster

HERE = pathlib.Path(__file__).resolve().parent
SCRIPT = HERE.parent / "spacing_grid.relay"


def point(spacing_km_s: float, mass_kg: float, script: str) -> dict:
    """One design: the network spaced by `spacing_km_s` carrying payloads of `mass_kg`."""
    import relay

    row = {"spacing_km_s": spacing_km_s, "payload_mass_kg": mass_kg}
    try:
        r = relay.run(script, spacing_dv=f"{spacing_km_s} km/s", payload_mass=f"{mass_kg} kg")
    except relay.RelayError as e:
        # A point that does not solve is a result too (a transfer through the Earth, ...).
        row.update(status="failed", reason=str(e).splitlines()[0])
        return row
    c = r.costs[0]
    row.update(
        status="ok",
        energy_km2_s2=c["energy_km2_s2"],
        eccentricity=c["eccentricity"],
        apsis_km=c["apsis_km"],
        max_v_rel_km_s=max(e.get("v_rel_km_s", 0.0) for e in r.events),
        mission_time_h=r.mission_time_s / 3600.0,
    )
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--address", help="a running Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers")
    ap.add_argument("--spacings", type=int, default=21, help="grid points in spacing")
    ap.add_argument("--masses", type=int, default=20, help="grid points in payload mass")
    ap.add_argument("--out", default="sweep_dask", help="folder for the CSV and the plot")
    args = ap.parse_args()

    spacings = np.round(np.linspace(0.3, 0.7, args.spacings), 4)
    masses = np.round(np.linspace(5.0, 100.0, args.masses), 3)
    grid = [(float(s), float(m)) for s in spacings for m in masses]

    if args.address:
        client = Client(args.address)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    print(f"{len(grid)} designs on {client}")
    t0 = time.perf_counter()
    futures = client.map(point, [g[0] for g in grid], [g[1] for g in grid],
                         [str(SCRIPT)] * len(grid), pure=True)
    rows = client.gather(futures)
    elapsed = time.perf_counter() - t0
    client.close()
    if cluster is not None:
        cluster.close()

    df = pd.DataFrame(rows).sort_values(["spacing_km_s", "payload_mass_kg"])
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    df.to_csv(out / "costs.csv", index=False)
    ok = df[df.status == "ok"]
    print(f"{len(ok)} of {len(df)} designs solved in {elapsed:.2f} s; wrote {out / 'costs.csv'}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = ok.pivot(index="payload_mass_kg", columns="spacing_km_s", values="energy_km2_s2")
    fig, ax = plt.subplots(figsize=(7, 5))
    mesh = ax.pcolormesh(table.columns, table.index, np.log10(table.values), shading="nearest")
    fig.colorbar(mesh, ax=ax, label="log10 energy cost [km^2/s^2]")
    ax.set_xlabel("spacing: departure delta-v between stations [km/s]")
    ax.set_ylabel("payload mass [kg]")
    ax.set_title("relay: network energy cost after one raise and one descent")
    fig.tight_layout()
    fig.savefig(out / "energy_cost.png", dpi=120)
    print(f"wrote {out / 'energy_cost.png'}")


if __name__ == "__main__":
    main()
