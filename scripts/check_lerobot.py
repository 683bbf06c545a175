"""Reads a TacStyle dataset with pyarrow alone and checks it against what LeRobot v3 expects.

Prints one JSON object describing what it found; exits non-zero with a message on the first
violation. Used by the data crate's tests; also handy on any LeRobot v3 folder.
"""
import json
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq


def fail(msg):
    print(f"check_lerobot: {msg}", file=sys.stderr)
    sys.exit(1)


def main(root: Path):
    info = json.loads((root / "meta/info.json").read_text())
    for key in ["codebase_version", "fps", "features", "total_episodes", "total_frames", "data_path", "splits"]:
        if key not in info:
            fail(f"info.json lacks {key}")
    if info["codebase_version"] != "v3.0":
        fail(f"codebase_version {info['codebase_version']}")
    data = pq.read_table(root / "data/chunk-000/file-000.parquet")
    meta = pq.ParquetFile(root / "data/chunk-000/file-000.parquet").metadata
    for name, feat in info["features"].items():
        if name not in data.column_names:
            fail(f"feature {name} missing from data parquet")
        t = data.schema.field(name).type
        if feat["shape"] == [1]:
            expected = {"float32": pa.float32(), "int64": pa.int64()}[feat["dtype"]]
            if t != expected:
                fail(f"{name}: {t} is not {expected}")
        else:
            if not pa.types.is_fixed_size_list(t) or t.list_size != feat["shape"][0] or t.value_type != pa.float32():
                fail(f"{name}: {t} is not fixed_size_list<float32>[{feat['shape'][0]}]")
    episodes = pq.read_table(root / "meta/episodes/chunk-000/file-000.parquet")
    tasks = pq.read_table(root / "meta/tasks.parquet")
    ep = episodes.to_pydict()
    d = data.to_pydict()
    if ep["episode_index"] != list(range(info["total_episodes"])):
        fail("episode_index not contiguous from 0")
    if len(d["index"]) != info["total_frames"] or d["index"] != list(range(info["total_frames"])):
        fail("index not 0..total_frames")
    fps = info["fps"]
    for i, (e, fi, ts) in enumerate(zip(d["episode_index"], d["frame_index"], d["timestamp"])):
        if abs(ts - fi / fps) > 1e-4:
            fail(f"row {i}: timestamp {ts} is not {fi}/{fps}")
    for e, a, b, n in zip(ep["episode_index"], ep["dataset_from_index"], ep["dataset_to_index"], ep["length"]):
        if b - a != n or set(d["episode_index"][a:b]) != {e}:
            fail(f"episode {e}: rows [{a}, {b}) do not hold it")
    out = {
        "fps": fps,
        "total_episodes": info["total_episodes"],
        "total_frames": info["total_frames"],
        "data_columns": data.column_names,
        "row_groups": meta.num_row_groups,
        "episode_columns": episodes.column_names,
        "tasks": tasks.to_pydict(),
        "pandas_index": json.loads(tasks.schema.metadata[b"pandas"])["index_columns"],
        "style_values": ep["style_value"],
        "first_state": d["observation.state"][0],
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main(Path(sys.argv[1]))
