"""Drives `tacstyle serve` with openpi-client from PyPI: reads the metadata, sends one recorded
episode (float32 arrays, a reset and a z with the first observation), prints the actions and the
error a malformed observation raises, as JSON. Arguments: PORT EPISODE_JSON Z."""

import json
import sys

import numpy as np
from openpi_client import websocket_client_policy

port, path, z = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
client = websocket_client_policy.WebsocketClientPolicy(host="127.0.0.1", port=port)
metadata = client.get_server_metadata()
actions = []
dtype = shape = None
for i, row in enumerate(json.load(open(path))):
    obs = {
        "observation.state": np.asarray(row["state"], dtype=np.float32),
        "observation.tactile": np.asarray(row["tactile"], dtype=np.float32),
    }
    if i == 0:
        obs["reset"] = True
        obs["z"] = np.float64(z)
    out = client.infer(obs)
    dtype, shape = str(out["actions"].dtype), list(out["actions"].shape)
    actions.append([float(x) for x in out["actions"][0]])
try:
    client.infer({"observation.state": np.zeros(6, np.float32), "observation.tactile": np.zeros(3, np.float32)})
    error = None
except RuntimeError as e:
    error = str(e)
print(json.dumps({"metadata": metadata, "actions": actions, "dtype": dtype, "shape": shape, "error": error}))
