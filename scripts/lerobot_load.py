"""Loads datasets with lerobot itself and checks what it reads against the parquet files.

    python scripts/lerobot_load.py DIR [DIR ...]

Needs Python >= 3.12 and `pip install 'lerobot[dataset]==0.6.1'` (lerobot 0.5 and later need
3.12). For each folder: `LeRobotDataset(repo_id, root=DIR)`, every frame read through it compared
with the data files read by pyarrow, a shuffled `DataLoader` batch, and a read with
`delta_timestamps` (a window of past states and future actions, padded at episode edges). Prints
one line per dataset; exits non-zero at the first difference.
"""
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import torch
from lerobot.datasets.lerobot_dataset import LeRobotDataset


def fail(msg):
    print(f"lerobot_load: {msg}", file=sys.stderr)
    sys.exit(1)


def check(root: Path):
    ds = LeRobotDataset(repo_id=f"local/{root.name}", root=root)
    files = sorted((root / "data").glob("chunk-*/file-*.parquet"))
    table = pq.read_table(files[0]) if len(files) == 1 else None
    rows = table.to_pylist() if table is not None else [r for f in files for r in pq.read_table(f).to_pylist()]
    if len(ds) != len(rows):
        fail(f"{root}: lerobot reads {len(ds)} frames, the data files hold {len(rows)}")
    vectors = [k for k, f in ds.features.items() if f["dtype"] in ("float32", "float64") and len(f["shape"]) == 1]
    for i, row in enumerate(rows):
        item = ds[i]
        for k in vectors:
            want = np.asarray(row[k], dtype=np.float32).reshape(-1)
            got = item[k].numpy().reshape(-1)
            if want.shape != got.shape or not np.array_equal(want, got):
                fail(f"{root}: frame {i} {k}: lerobot {got} vs parquet {want}")
        if int(item["episode_index"]) != row["episode_index"] or int(item["index"]) != row["index"]:
            fail(f"{root}: frame {i}: indices differ")
        if not isinstance(item["task"], str) or not item["task"]:
            fail(f"{root}: frame {i}: no task sentence")
    batch = next(iter(torch.utils.data.DataLoader(ds, batch_size=16, shuffle=True, num_workers=0)))
    state_dim = ds.features["observation.state"]["shape"][0]
    if tuple(batch["observation.state"].shape) != (min(16, len(ds)), state_dim):
        fail(f"{root}: batch shape {tuple(batch['observation.state'].shape)}")
    dt = 1.0 / ds.fps
    windowed = LeRobotDataset(
        repo_id=f"local/{root.name}",
        root=root,
        delta_timestamps={"observation.state": [-2 * dt, -dt, 0.0], "action": [0.0, dt, 2 * dt]},
    )
    first = windowed[0]
    if tuple(first["observation.state"].shape) != (3, state_dim):
        fail(f"{root}: windowed state shape {tuple(first['observation.state'].shape)}")
    if first["observation.state_is_pad"].tolist() != [True, True, False]:
        fail(f"{root}: the first frame's past is not padded: {first['observation.state_is_pad'].tolist()}")
    tasks = sorted({str(t) for t in ds.meta.tasks.index})
    print(
        f"{root}: lerobot reads {ds.num_episodes} episodes, {len(ds)} frames at {ds.fps} fps, "
        f"{len(vectors)} vector features equal to the parquet values, tasks {tasks}"
    )


if __name__ == "__main__":
    if len(sys.argv) < 2:
        fail("usage: lerobot_load.py DIR [DIR ...]")
    for arg in sys.argv[1:]:
        check(Path(arg))
